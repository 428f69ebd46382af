#include "encoders.h"

#include <Arduino.h>

#include "pins.h"

void encoders_begin(encoders_t *e)
{
    pinMode(PIN_ENCODER_LEFT, INPUT);
    pinMode(PIN_ENCODER_RIGHT, INPUT);
    e->left = 0;
    e->right = 0;
    e->last_left = (uint8_t)digitalRead(PIN_ENCODER_LEFT);
    e->last_right = (uint8_t)digitalRead(PIN_ENCODER_RIGHT);
}

void encoders_poll(encoders_t *e)
{
    uint8_t left = (uint8_t)digitalRead(PIN_ENCODER_LEFT);
    uint8_t right = (uint8_t)digitalRead(PIN_ENCODER_RIGHT);
    if (left && !e->last_left) {
        e->left++;
    }
    if (right && !e->last_right) {
        e->right++;
    }
    e->last_left = left;
    e->last_right = right;
}
