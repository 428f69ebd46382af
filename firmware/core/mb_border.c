#include "mb_border.h"

static uint8_t posts_in_frame(const mb_params_t *p, const mb_frame_t *f)
{
    uint8_t seen = 0;
    if (p->post_left_us[0] <= f->td_us[2] && f->td_us[2] <= p->post_left_us[1]) {
        seen |= MB_POST_LEFT;
    }
    if (p->post_right_us[0] <= f->td_us[3] && f->td_us[3] <= p->post_right_us[1]) {
        seen |= MB_POST_RIGHT;
    }
    return seen;
}

uint8_t mb_detect_border(const mb_params_t *p, const mb_frame_t *f, int32_t pulse_sum_since_exit,
                         uint8_t *seen)
{
    uint8_t posts;
    /* Sums, not means: twice the mean pulses. */
    if (pulse_sum_since_exit < 2 * (int32_t)p->min_pulses_between_borders) {
        *seen = 0;
        return 0;
    }
    if (p->strategy == MB_Y_AND_Z) {
        *seen = 0;
        return f->mag_uT[1] < p->y_below_uT || f->mag_uT[2] > p->z_above_uT;
    }
    if (p->strategy == MB_Y_AND_Z_BOTH) {
        *seen = 0;
        return f->mag_uT[1] < p->y_below_uT && f->mag_uT[2] > p->z_above_uT;
    }
    if (f->mag_uT[1] >= p->y_below_uT) {
        *seen = 0;
        return 0;
    }
    posts = (uint8_t)((p->within_dip ? *seen : 0u) | posts_in_frame(p, f));
    *seen = posts;
    return posts == MB_BOTH_POSTS;
}
