/* The supervising level (section 5): the state machine that executes a plan.
 * mazebot_lab/robot/supervisor.py, line for line.
 *
 * One control tick: mb_tick_begin, mb_receive for each host message that arrived, then
 * mb_run on the tick's frame (or mb_step for all three). */
#ifndef MB_SUPERVISOR_H
#define MB_SUPERVISOR_H

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

void mb_init(mb_state_t *s);
void mb_tick_begin(mb_output_t *out);
void mb_receive(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, const mb_message_t *m,
                mb_output_t *out);
void mb_run(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, mb_output_t *out);
void mb_step(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, const mb_message_t *inbox,
             uint8_t n_inbox, mb_output_t *out);

#ifdef __cplusplus
}
#endif

#endif
