#include "link_serial.h"

#include <Arduino.h>

#include "tables.h"

void link_begin(mb_link_t *link, const mb_link_params_t *params)
{
    Serial.begin(MB_LINK_BAUD);
    mb_link_init(link, params);
}

void link_poll(mb_link_t *link)
{
    while (Serial.available() > 0) {
        mb_link_rx(link, (uint8_t)Serial.read(), millis());
    }
}

uint16_t link_backlog(void)
{
    /* The ring buffer holds at most SERIAL_TX_BUFFER_SIZE - 1 bytes. */
    return (uint16_t)(SERIAL_TX_BUFFER_SIZE - 1 - Serial.availableForWrite());
}

void link_write(void *ctx, const uint8_t *frame, uint8_t n)
{
    (void)ctx;
    Serial.write(frame, n);
}
