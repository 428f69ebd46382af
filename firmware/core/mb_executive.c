#include "mb_executive.h"

const mb_command_t MB_STOP_COMMAND = {0, 0, 1, 1, MB_NO_LIMIT, MB_NO_LIMIT, MB_NO_LIMIT};

uint8_t mb_spot_turn(const mb_params_t *p, uint8_t action, int32_t left, int32_t right,
                     mb_command_t *command)
{
    uint8_t left_done = left >= (int32_t)p->turn_pulses[action][0];
    uint8_t right_done = right >= (int32_t)p->turn_pulses[action][1];
    command->duty_left = left_done ? 0 : p->turn_duty[action][0];
    command->duty_right = right_done ? 0 : p->turn_duty[action][1];
    command->dir_left = p->turn_dir[action][0];
    command->dir_right = p->turn_dir[action][1];
    command->stop_left_at = MB_NO_LIMIT;
    command->stop_right_at = MB_NO_LIMIT;
    command->stop_sum_at = MB_NO_LIMIT;
    return left_done && right_done;
}

/* A reading past the last bin's end (the timeout) belongs to the last bin. */
static uint8_t bin_index(const uint16_t *highs_us, uint8_t n, uint16_t td_us)
{
    uint8_t i;
    for (i = 0; i < n; i++) {
        if (td_us <= highs_us[i]) {
            return i;
        }
    }
    return (uint8_t)(n - 1);
}

uint8_t mb_lookup(const mb_params_t *p, uint16_t td_left_us, uint16_t td_right_us)
{
    uint8_t row = bin_index(p->left_bin_high_us, p->n_left_bins, td_left_us);
    uint8_t col = bin_index(p->right_bin_high_us, p->n_right_bins, td_right_us);
    return p->decision[row][col];
}

uint8_t mb_linear(const mb_params_t *p, const mb_frame_t *f, mb_command_t *command)
{
    uint8_t decision;
    if (p->hold_at_borders && f->mag_uT[1] < p->hold_below_uT) {
        decision = MB_KD;
    } else {
        decision = mb_lookup(p, f->td_us[2], f->td_us[3]);
    }
    mb_steer(p, decision, command);
    return decision;
}

void mb_steer(const mb_params_t *p, uint8_t decision, mb_command_t *command)
{
    command->duty_left = p->linear_duty[decision][0];
    command->duty_right = p->linear_duty[decision][1];
    command->dir_left = p->forward_dir[0];
    command->dir_right = p->forward_dir[1];
    command->stop_left_at = MB_NO_LIMIT;
    command->stop_right_at = MB_NO_LIMIT;
    command->stop_sum_at = MB_NO_LIMIT;
}

uint8_t mb_front_blocked(const mb_params_t *p, const mb_frame_t *f)
{
    return f->td_us[0] < p->front_stop_us || f->td_us[1] < p->front_stop_us;
}
