/* Wheel encoders: single-channel optical discs (38 divisions), counted by polling.
 * Owns no timer or interrupt: call encoders_poll on every pass of the main loop (and from
 * inside long waits) so no edge is missed. Counts rising edges; no direction. */
#ifndef MB_ENCODERS_H
#define MB_ENCODERS_H

#include <stdint.h>

typedef struct {
    int32_t left;  /* pulses since power-on */
    int32_t right;
    uint8_t last_left;
    uint8_t last_right;
} encoders_t;

void encoders_begin(encoders_t *e);
void encoders_poll(encoders_t *e);

#endif
