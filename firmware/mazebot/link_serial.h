/* The HC-05 on the hardware serial port (pins 0 and 1, USART0 and its interrupts, owned
 * by the Arduino core's Serial): link frames in and out.
 *
 * link_poll moves received bytes into the decoder until a whole host message is waiting;
 * then it stops reading (the UART's 64-byte buffer holds what comes meanwhile, about 48
 * bytes a tick at 9600 baud) until the control tick has taken the message, because a
 * plan's codes stay in the decoder's line buffer (no copy). */
#ifndef MB_LINK_SERIAL_H
#define MB_LINK_SERIAL_H

#include "mb_codec.h"
#include "mb_types.h"

typedef struct {
    mb_decoder_t decoder;
    mb_message_t message;
    uint8_t waiting; /* ``message`` holds a host message the tick has not taken yet */
} link_t;

void link_begin(link_t *link);
void link_poll(link_t *link);
/* The waiting host message, or 0; link_taken when the tick is done with it. */
const mb_message_t *link_message(const link_t *link);
void link_taken(link_t *link);
void link_send(const mb_message_t *messages, uint8_t count);

#endif
