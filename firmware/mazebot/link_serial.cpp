#include "link_serial.h"

#include <Arduino.h>

#include "config.h"

#define ROBOT_FRAME_MAX 24 /* "$F,65535,65535,E*HH\n" is 20 bytes */

void link_begin(link_t *link)
{
    Serial.begin(MB_LINK_BAUD);
    mb_decoder_init(&link->decoder);
    link->waiting = 0;
}

void link_poll(link_t *link)
{
    while (!link->waiting && Serial.available() > 0) {
        uint8_t byte = (uint8_t)Serial.read();
        if (mb_decoder_feed(&link->decoder, byte, &link->message)) {
            /* The robot takes host messages only; anything else is dropped here. */
            uint8_t kind = link->message.kind;
            link->waiting =
                kind == MB_MSG_PLAN || kind == MB_MSG_NO_CHANGE || kind == MB_MSG_RESUME;
        }
    }
}

const mb_message_t *link_message(const link_t *link)
{
    return link->waiting ? &link->message : 0;
}

void link_taken(link_t *link)
{
    link->waiting = 0;
}

void link_send(const mb_message_t *messages, uint8_t count)
{
    uint8_t frame[ROBOT_FRAME_MAX];
    uint8_t i;
    for (i = 0; i < count; i++) {
        size_t n = mb_encode(&messages[i], frame, sizeof(frame));
        if (n) {
            Serial.write(frame, n);
        }
    }
}
