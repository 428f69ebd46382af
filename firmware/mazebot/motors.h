/* The L293D drive: PWM on pins 9 and 10 (timer 1, Arduino's 490 Hz phase-correct PWM),
 * direction on 12 and 13. motors_apply drives the control core's command; motors_enforce,
 * called on every pass of the main loop, cuts a wheel the moment its encoder total reaches
 * the command's limit (Table 2's ne between two control ticks). */
#ifndef MB_MOTORS_H
#define MB_MOTORS_H

#include "encoders.h"
#include "mb_types.h"

void motors_begin(void);
void motors_apply(const mb_command_t *command, const encoders_t *e);
void motors_enforce(const mb_command_t *command, const encoders_t *e);

#endif
