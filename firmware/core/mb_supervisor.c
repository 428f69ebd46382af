#include "mb_supervisor.h"

#include <string.h>

#include "mb_border.h"
#include "mb_executive.h"

void mb_init(mb_state_t *s)
{
    memset(s, 0, sizeof(*s));
    s->operation = MB_IDLE;
    s->resume_operation = MB_IDLE;
}

void mb_tick_begin(mb_output_t *out)
{
    out->n_events = 0;
    out->n_outbox = 0;
}

static void emit(mb_output_t *out, uint8_t code, uint8_t n, int32_t a0, int32_t a1, int32_t a2,
                 int32_t a3, int32_t a4)
{
    mb_event_t *e;
    if (out->n_events >= MB_MAX_EVENTS) {
        return;
    }
    e = &out->events[out->n_events++];
    e->code = code;
    e->args[0] = n > 0 ? a0 : 0;
    e->args[1] = n > 1 ? a1 : 0;
    e->args[2] = n > 2 ? a2 : 0;
    e->args[3] = n > 3 ? a3 : 0;
    e->args[4] = n > 4 ? a4 : 0;
}

static void send(mb_output_t *out, uint8_t kind, uint16_t plan_id, uint16_t action_index,
                 uint8_t reason)
{
    mb_message_t *m;
    if (out->n_outbox >= MB_MAX_OUTBOX) {
        return;
    }
    m = &out->outbox[out->n_outbox++];
    m->kind = kind;
    m->reason = reason;
    m->plan_id = plan_id;
    m->action_index = action_index;
    m->n_actions = 0;
    m->actions = 0;
    m->packed = 0;
}

static void reset(mb_state_t *s, const mb_frame_t *f)
{
    s->reset_left = f->enc_left;
    s->reset_right = f->enc_right;
}

/* The plan's code at ``index``; a stop past its end (the state machine never asks). */
static uint8_t plan_at(const mb_state_t *s, int32_t index)
{
    return (index >= 0 && index < (int32_t)s->plan_length) ? s->plan[index] : (uint8_t)MB_STOP;
}

static int16_t action_code(const mb_state_t *s)
{
    if (s->operation == MB_CHANGE_ORIENTATION) {
        return s->turn_action;
    }
    if (s->action_index >= 0 && s->action_index < (int32_t)s->plan_length) {
        return s->plan[s->action_index];
    }
    return -1;
}

static void begin_change_orientation(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f)
{
    uint8_t turning;
    reset(s, f);
    s->turn_action = plan_at(s, s->action_index);
    s->correction_ticks = 0; /* the turn ahead squares the robot to a new corridor */
    /* A turn waits for the robot to stand (-1: at least one tick); keep and stop do not. */
    turning = p->turn_pulses[s->turn_action][0] != 0 || p->turn_pulses[s->turn_action][1] != 0;
    s->turn_seen_left = -1;
    s->turn_seen_right = -1;
    s->settle_ticks = 0;
    s->quiet_ticks = 0;
    s->turn_started = !turning;
    s->operation = MB_CHANGE_ORIENTATION;
}

static void adopt(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, const mb_message_t *m,
                  mb_output_t *out)
{
    uint8_t where;
    if (m->n_actions > MB_PLAN_CAPACITY) {
        emit(out, MB_EV_PLAN_REJECTED, 3, m->plan_id, m->n_actions, MB_PLAN_CAPACITY, 0, 0);
        return;
    }
    if (m->packed) {
        uint16_t i;
        for (i = 0; i < m->n_actions; i++) {
            s->plan[i] = (uint8_t)((m->actions[i >> 1] >> ((i & 1u) * 4u)) & 15u);
        }
    } else {
        memcpy(s->plan, m->actions, m->n_actions);
    }
    s->plan_length = m->n_actions;
    s->plan_id = m->plan_id;
    if (s->operation == MB_IDLE || s->operation == MB_STOPPED) {
        /* A reactivation by the host: the loop opens here with 'change orientation'. */
        s->action_index = 0;
        emit(out, MB_EV_PLAN_RECEIVED, 2, m->plan_id, MB_STARTS_HERE, 0, 0, 0);
        begin_change_orientation(s, p, f);
        return;
    }
    if (s->operation == MB_CHANGE_ORIENTATION && f->enc_left == s->reset_left &&
        f->enc_right == s->reset_right) {
        /* No wheel has counted a pulse of this cell's turn: the new plan's turn replaces it. */
        s->action_index = 0;
        s->turn_action = plan_at(s, 0);
        where = MB_IN_THIS_CELL;
    } else if (s->operation == MB_ENTER_CELL) {
        s->action_index = 0;
        where = MB_IN_CELL_ENTERED;
    } else {
        /* Mid-turn or leaving the cell: this cell's action goes on, the plan starts next. */
        s->action_index = -1;
        where = MB_IN_NEXT_CELL;
    }
    emit(out, MB_EV_PLAN_RECEIVED, 2, m->plan_id, where, 0, 0, 0);
}

void mb_receive(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, const mb_message_t *m,
                mb_output_t *out)
{
    if (m->kind == MB_MSG_PLAN) {
        adopt(s, p, f, m, out);
    } else if (m->kind == MB_MSG_RESUME && s->operation == MB_STOPPED) {
        s->operation = s->resume_operation;
        emit(out, MB_EV_RESUMED, 1, s->operation, 0, 0, 0, 0);
    }
    /* NO_CHANGE: the plan stands. Robot-to-host kinds do not come this way. */
}

/* Stand while the wheels may still turn: until enough ticks brought no new pulse, at most
 * the settle limit. */
static uint8_t settling(mb_state_t *s, const mb_params_t *p)
{
    if (s->quiet_ticks >= p->turn_settle_quiet_ticks || s->settle_ticks >= p->turn_settle_ticks) {
        return 0;
    }
    s->settle_ticks++;
    return 1;
}

static uint8_t border(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, int32_t pulse_sum)
{
    uint8_t before = s->posts_seen;
    uint8_t found = mb_detect_border(p, f, pulse_sum - s->exit_start_sum, &s->posts_seen);
    uint8_t new_posts;
    if (!before && s->posts_seen) { /* this dip's first post */
        s->first_post_left = f->enc_left;
        s->first_post_right = f->enc_right;
    }
    new_posts = (uint8_t)(s->posts_seen & ~before);
    if (new_posts & MB_POST_LEFT) {
        s->left_post_sum = f->enc_left + f->enc_right;
    }
    if (new_posts & MB_POST_RIGHT) {
        s->right_post_sum = f->enc_left + f->enc_right;
    }
    return found;
}

/* Linear displacement: a pending heading correction first, else Tables 4 and 5. */
static uint8_t linear(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f,
                      mb_command_t *command)
{
    uint8_t decision;
    if (s->correction_ticks == 0) {
        return mb_linear(p, f, command);
    }
    if (s->correction_ticks > 0) {
        decision = MB_TL;
        s->correction_ticks--;
    } else {
        decision = MB_TR;
        s->correction_ticks++;
    }
    mb_steer(p, decision, command);
    return decision;
}

/* At a border: the yaw the two posts' readings show, as TL/TR ticks to drive. A robot
 * yawed to the right reaches its left post first; it turns left to square up. */
static void heading_from_posts(mb_state_t *s, const mb_params_t *p, mb_output_t *out)
{
    int32_t gap;
    int32_t ticks;
    if (!p->correction_q8 || s->posts_seen != MB_BOTH_POSTS) {
        return;
    }
    gap = s->right_post_sum - s->left_post_sum; /* > 0: the left post came first */
    ticks = ((gap < 0 ? -gap : gap) * (int32_t)p->correction_q8 + 128) >> 8;
    if (ticks > (int32_t)p->max_correction_ticks) {
        ticks = p->max_correction_ticks;
    }
    if (ticks) {
        s->correction_ticks = (int16_t)(gap > 0 ? ticks : -ticks);
        emit(out, MB_EV_HEADING_CORRECTION, 2, gap, s->correction_ticks, 0, 0, 0);
    }
}

static void finish(mb_state_t *s, uint8_t reason, mb_output_t *out, mb_command_t *command)
{
    s->operation = MB_IDLE;
    send(out, MB_MSG_PLAN_FINISHED, s->plan_id, (uint16_t)s->action_index, reason);
    emit(out, MB_EV_PLAN_FINISHED, 3, s->plan_id, s->action_index, reason, 0, 0);
    *command = MB_STOP_COMMAND;
}

/* Integer halves rounded down, as Python's // does. */
static int32_t floor_half(int32_t sum)
{
    return sum >= 0 ? sum / 2 : -((-sum + 1) / 2);
}

/* The current operation on ``f``; returns the decision (MB_NO_DECISION outside linear
 * displacement). ``depth`` 0 may run once more: a new cell's turn starts on its tick. */
static uint8_t run(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, mb_output_t *out,
                   mb_command_t *command, uint8_t depth)
{
    int32_t left = f->enc_left - s->reset_left;
    int32_t right = f->enc_right - s->reset_right;
    uint8_t decision;
    if (s->operation == MB_CHANGE_ORIENTATION) {
        uint8_t moving = left != s->turn_seen_left || right != s->turn_seen_right;
        s->turn_seen_left = left;
        s->turn_seen_right = right;
        if (moving) {
            s->quiet_ticks = 0;
        } else if (s->quiet_ticks < UINT16_MAX) {
            s->quiet_ticks++;
        }
        if (!s->turn_started) {
            if (settling(s, p)) {
                *command = MB_STOP_COMMAND;
                return MB_NO_DECISION;
            }
            reset(s, f); /* the turn counts its pulses from standstill */
            left = right = 0;
            s->turn_seen_left = s->turn_seen_right = 0;
            s->settle_ticks = 0;
            s->quiet_ticks = 0;
            s->turn_started = 1;
        }
        if (!mb_spot_turn(p, s->turn_action, left, right, command)) {
            /* The main loop cuts each wheel at its ne, between ticks (Table 2). */
            uint16_t ne_left = p->turn_pulses[s->turn_action][0];
            uint16_t ne_right = p->turn_pulses[s->turn_action][1];
            command->stop_left_at = ne_left ? s->reset_left + ne_left : MB_NO_LIMIT;
            command->stop_right_at = ne_right ? s->reset_right + ne_right : MB_NO_LIMIT;
            return MB_NO_DECISION;
        }
        if (settling(s, p)) {
            *command = MB_STOP_COMMAND;
            return MB_NO_DECISION;
        }
        /* At -1 a new plan replaced the rest of the old one and starts in the next cell. */
        if (s->action_index >= 0 && s->turn_action == MB_STOP) {
            finish(s, MB_FINISH_STOP, out, command);
            return MB_NO_DECISION;
        }
        if (s->action_index >= 0 && s->action_index + 1 >= (int32_t)s->plan_length) {
            finish(s, MB_FINISH_ACTIONS_RAN_OUT, out, command);
            return MB_NO_DECISION;
        }
        s->operation = MB_EXIT_CELL;
        s->exit_start_sum = left + right;
        s->posts_seen = 0;
    }
    if ((s->operation == MB_EXIT_CELL || s->operation == MB_ENTER_CELL) &&
        mb_front_blocked(p, f)) {
        s->resume_operation = s->operation;
        s->operation = MB_STOPPED;
        send(out, MB_MSG_STOPPED, 0, 0, MB_STOP_FRONT);
        emit(out, MB_EV_FRONT_STOP, 2, f->td_us[0], f->td_us[1], 0, 0, 0);
        *command = MB_STOP_COMMAND;
        return MB_NO_DECISION;
    }
    if (s->operation == MB_EXIT_CELL && border(s, p, f, left + right)) {
        reset(s, f);
        if (p->at_midpoint) {
            /* A yawed robot sees its two posts apart: the middle of its front crossed the
             * border halfway between. */
            s->reset_left = floor_half(s->first_post_left + f->enc_left);
            s->reset_right = floor_half(s->first_post_right + f->enc_right);
        }
        left = f->enc_left - s->reset_left;
        right = f->enc_right - s->reset_right;
        s->action_index++;
        s->plan_requested = 0;
        s->operation = MB_ENTER_CELL;
        emit(out, MB_EV_BORDER_DETECTED, 5, s->action_index, f->mag_uT[1], f->mag_uT[2],
             f->td_us[2], f->td_us[3]);
        heading_from_posts(s, p, out);
    }
    if (s->operation == MB_ENTER_CELL) {
        if (!s->plan_requested && left + right >= 2 * (int32_t)p->plan_request_pulses) {
            s->plan_requested = 1;
            send(out, MB_MSG_PLAN_REQUEST, s->plan_id, (uint16_t)s->action_index, 0);
            emit(out, MB_EV_PLAN_REQUEST, 2, s->plan_id, s->action_index, 0, 0, 0);
        }
        if (left + right >= 2 * (int32_t)p->entrance_pulses) {
            begin_change_orientation(s, p, f);
            /* The new cell's turn starts this tick; a 'keep direction' falls through to the
             * exit at once. At most one more level: the encoders were just reset. */
            if (depth == 0) {
                return run(s, p, f, out, command, 1);
            }
        }
    }
    if (s->operation == MB_ENTER_CELL) {
        decision = linear(s, p, f, command);
        if (action_code(s) != MB_KEEP) {
            /* The robot stops at the centre to turn: the main loop cuts both wheels. */
            command->stop_sum_at =
                s->reset_left + s->reset_right + 2 * (int32_t)p->entrance_pulses;
        }
        return decision;
    }
    if (s->operation == MB_EXIT_CELL) {
        return linear(s, p, f, command);
    }
    *command = MB_STOP_COMMAND; /* idle or stopped */
    return MB_NO_DECISION;
}

void mb_run(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, mb_output_t *out)
{
    out->decision = run(s, p, f, out, &out->command, 0);
    out->operation = s->operation;
    out->action_index = s->action_index;
    out->action_code = action_code(s);
    out->enc_left_since_reset = f->enc_left - s->reset_left;
    out->enc_right_since_reset = f->enc_right - s->reset_right;
}

void mb_step(mb_state_t *s, const mb_params_t *p, const mb_frame_t *f, const mb_message_t *inbox,
             uint8_t n_inbox, mb_output_t *out)
{
    uint8_t i;
    mb_tick_begin(out);
    for (i = 0; i < n_inbox; i++) {
        mb_receive(s, p, f, &inbox[i], out);
    }
    mb_run(s, p, f, out);
}
