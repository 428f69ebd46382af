/* The HC-05 on the hardware serial port (pins 0 and 1, USART0 and its interrupts, owned
 * by the Arduino core's Serial): the link's bytes in and out (docs/link_protocol.md).
 *
 * link_poll hands every received byte to the robot end (mb_link_rx) as it comes, with the
 * time; a plan's chunks are copied into the link's own buffer, so reading never waits for
 * the tick. link_write is mb_link_tx's writer; link_backlog the bytes still in the send
 * buffer, which the telemetry's budget counts. */
#ifndef MB_LINK_SERIAL_H
#define MB_LINK_SERIAL_H

#include "mb_link.h"

void link_begin(mb_link_t *link, const mb_link_params_t *params);
void link_poll(mb_link_t *link);
uint16_t link_backlog(void);
void link_write(void *ctx, const uint8_t *frame, uint8_t n);

#endif
