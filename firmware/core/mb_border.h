/* Cell-border detection (section 6.3): y_and_posts (this paper) or y_and_z (2016), with
 * the debounce. mazebot_lab/robot/localization.py, line for line. */
#ifndef MB_BORDER_H
#define MB_BORDER_H

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MB_POST_LEFT 1u
#define MB_POST_RIGHT 2u
#define MB_BOTH_POSTS 3u

/* 1 when ``f`` shows a border; ``*seen`` carries the posts seen in the current dip (0 when
 * the exit began). ``pulse_sum_since_exit`` is left + right pulses. */
uint8_t mb_detect_border(const mb_params_t *p, const mb_frame_t *f, int32_t pulse_sum_since_exit,
                         uint8_t *seen);

#ifdef __cplusplus
}
#endif

#endif
