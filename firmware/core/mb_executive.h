/* The executive level (section 6.2): Table 2 spot turns, Tables 4 and 5 linear
 * displacement, the front stop. mazebot_lab/robot/executive.py, line for line. */
#ifndef MB_EXECUTIVE_H
#define MB_EXECUTIVE_H

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

extern const mb_command_t MB_STOP_COMMAND; /* both duties 0, forward, no limits */

/* Table 2 for ``action`` at these pulses since the reset; returns 1 when both wheels have
 * counted their ne. */
uint8_t mb_spot_turn(const mb_params_t *p, uint8_t action, int32_t left, int32_t right,
                     mb_command_t *command);
/* Table 4 on the side sensors (with the hold over a landmark); the command from Table 5. */
uint8_t mb_linear(const mb_params_t *p, const mb_frame_t *f, mb_command_t *command);
/* Table 5's command for ``decision`` (mb_decision), whatever the sensors read. */
void mb_steer(const mb_params_t *p, uint8_t decision, mb_command_t *command);
uint8_t mb_lookup(const mb_params_t *p, uint16_t td_left_us, uint16_t td_right_us);
uint8_t mb_front_blocked(const mb_params_t *p, const mb_frame_t *f);

#ifdef __cplusplus
}
#endif

#endif
