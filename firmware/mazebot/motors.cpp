#include "motors.h"

#include <Arduino.h>

#include "pins.h"

static uint8_t cut_left, cut_right; /* the wheel is held at duty 0 until the next command */

void motors_begin(void)
{
    pinMode(PIN_DIR_LEFT, OUTPUT);
    pinMode(PIN_DIR_RIGHT, OUTPUT);
    analogWrite(PIN_PWM_LEFT, 0);
    analogWrite(PIN_PWM_RIGHT, 0);
}

void motors_enforce(const mb_command_t *c, const encoders_t *e)
{
    /* MotorCommand.cut: a limit reached cuts its wheel, the sum cuts both. */
    uint8_t sum = c->stop_sum_at > MB_NO_LIMIT && e->left + e->right >= c->stop_sum_at;
    uint8_t left = sum || (c->stop_left_at > MB_NO_LIMIT && e->left >= c->stop_left_at);
    uint8_t right = sum || (c->stop_right_at > MB_NO_LIMIT && e->right >= c->stop_right_at);
    if (left && !cut_left) {
        analogWrite(PIN_PWM_LEFT, 0);
        cut_left = 1;
    }
    if (right && !cut_right) {
        analogWrite(PIN_PWM_RIGHT, 0);
        cut_right = 1;
    }
}

void motors_apply(const mb_command_t *c, const encoders_t *e)
{
    cut_left = cut_right = 0;
    digitalWrite(PIN_DIR_LEFT, c->dir_left ? HIGH : LOW);
    digitalWrite(PIN_DIR_RIGHT, c->dir_right ? HIGH : LOW);
    motors_enforce(c, e); /* a limit already reached holds its wheel from the start */
    if (!cut_left) {
        analogWrite(PIN_PWM_LEFT, c->duty_left);
    }
    if (!cut_right) {
        analogWrite(PIN_PWM_RIGHT, c->duty_right);
    }
}
