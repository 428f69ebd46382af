/* The control core's data: parameters, frame, command, link messages, events, state.
 *
 * Portable C99 with fixed-width types, no heap, no floating point: it builds for the
 * ATmega328P (int is 16 bits there) and for the host (mazebot_lab.firmware.host loads it
 * with ctypes). Each struct mirrors a Python type of mazebot_lab/robot/ field for field.
 */
#ifndef MB_TYPES_H
#define MB_TYPES_H

#include <stdint.h>

#define MB_N_ACTIONS 5     /* Table 1: codes 0..4 */
#define MB_MAX_BINS 8      /* Table 4: at most this many tdL and tdR bins */
#define MB_N_DECISIONS 3   /* Table 5: KD, TL, TR */
#define MB_NO_LIMIT (-1L)  /* a pulse limit that is not set */
#define MB_PLAN_CAPACITY 286 /* action codes in the plan buffer (mazebot_lab/robot/plan.py) */
#define MB_MAX_EVENTS 8    /* events kept per tick */
#define MB_MAX_OUTBOX 4    /* messages sent per tick (a tick sends at most 3) */
#define MB_EVENT_ARGS 5

enum mb_action { MB_KEEP = 0, MB_LEFT = 1, MB_RIGHT = 2, MB_BACK = 3, MB_STOP = 4 };
enum mb_decision { MB_KD = 0, MB_TL = 1, MB_TR = 2, MB_NO_DECISION = 255 };
enum mb_operation {
    MB_IDLE = 0,
    MB_CHANGE_ORIENTATION = 1,
    MB_EXIT_CELL = 2,
    MB_ENTER_CELL = 3,
    MB_STOPPED = 4
};
/* y_and_z: either axis (combine=either) or both in one reading (combine=both) */
enum mb_strategy { MB_Y_AND_POSTS = 0, MB_Y_AND_Z = 1, MB_Y_AND_Z_BOTH = 2 };

/* The controller's message kinds (a letter each; on the link they cross as the frames of
 * docs/link_protocol.md, mb_link.c). */
enum mb_kind {
    MB_MSG_PLAN = 'P',
    MB_MSG_NO_CHANGE = 'N',
    MB_MSG_RESUME = 'R',
    MB_MSG_PLAN_REQUEST = 'Q',
    MB_MSG_PLAN_FINISHED = 'F',
    MB_MSG_STOPPED = 'X'
};
enum mb_finish_reason { MB_FINISH_STOP = 0, MB_FINISH_ACTIONS_RAN_OUT = 1 };
enum mb_stop_reason { MB_STOP_FRONT = 0 };

/* mazebot_lab.robot.events.EventCode */
enum mb_event_code {
    MB_EV_BORDER_DETECTED = 0, /* action_index, y_uT, z_uT, tdL_us, tdR_us */
    MB_EV_FRONT_STOP = 1,      /* front_left_us, front_right_us */
    MB_EV_PLAN_REQUEST = 2,    /* plan_id, action_index */
    MB_EV_PLAN_FINISHED = 3,   /* plan_id, action_index, mb_finish_reason */
    MB_EV_PLAN_RECEIVED = 4,   /* plan_id, where (mb_plan_start) */
    MB_EV_RESUMED = 5,         /* the mb_operation resumed */
    MB_EV_PLAN_REJECTED = 6,   /* plan_id, actions, MB_PLAN_CAPACITY */
    MB_EV_HEADING_CORRECTION = 7 /* pulse-sum gap (right post - left), signed ticks (+ TL) */
};
enum mb_plan_start {
    MB_STARTS_HERE = 0,
    MB_IN_THIS_CELL = 1,
    MB_IN_CELL_ENTERED = 2,
    MB_IN_NEXT_CELL = 3
};

/* mazebot_lab.robot.params.ControllerParams; pairs are [left, right]. */
typedef struct {
    uint8_t turn_duty[MB_N_ACTIONS][2];    /* Table 2 D, 0..255 */
    uint8_t turn_dir[MB_N_ACTIONS][2];     /* Table 2 rd, 1 forward */
    uint16_t turn_pulses[MB_N_ACTIONS][2]; /* Table 2 ne */
    uint8_t n_left_bins;
    uint8_t n_right_bins;
    uint16_t left_bin_high_us[MB_MAX_BINS];  /* Table 4 rows' inclusive upper ends */
    uint16_t right_bin_high_us[MB_MAX_BINS]; /* Table 4 columns' */
    uint8_t decision[MB_MAX_BINS][MB_MAX_BINS]; /* mb_decision [row][column] */
    uint8_t linear_duty[MB_N_DECISIONS][2];  /* Table 5 (DL, DR) */
    uint8_t forward_dir[2];
    uint16_t front_stop_us;
    uint16_t entrance_pulses;
    uint16_t plan_request_pulses;
    int16_t y_below_uT;
    uint16_t post_left_us[2];
    uint16_t post_right_us[2];
    uint8_t strategy; /* mb_strategy */
    uint8_t within_dip;
    uint8_t at_midpoint;
    int16_t z_above_uT;
    uint16_t min_pulses_between_borders;
    uint16_t turn_settle_ticks;
    uint16_t turn_settle_quiet_ticks;
    uint8_t hold_at_borders;
    int16_t hold_below_uT;
    uint16_t correction_q8;       /* heading from the posts: ticks per pulse-sum gap, /256 */
    uint16_t max_correction_ticks;
} mb_params_t;

/* One tick's readings: td in us (front_left, front_right, side_left, side_right), flux in
 * whole uT (x, y, z), encoder totals since power-on. */
typedef struct {
    uint16_t td_us[4];
    int16_t mag_uT[3];
    int32_t enc_left;
    int32_t enc_right;
} mb_frame_t;

/* Duty 0..255 and rd per side; the main loop cuts a wheel at its limit (encoder totals). */
typedef struct {
    uint8_t duty_left;
    uint8_t duty_right;
    uint8_t dir_left;
    uint8_t dir_right;
    int32_t stop_left_at;
    int32_t stop_right_at;
    int32_t stop_sum_at;
} mb_command_t;

/* A controller message of any kind; a plan's codes are not copied, ``actions`` points at
 * them: one code a byte, or two (``packed``: code i in byte i / 2, the low nibble first). */
typedef struct {
    uint8_t kind;   /* mb_kind */
    uint8_t reason; /* PLAN_FINISHED: mb_finish_reason; STOPPED: mb_stop_reason */
    uint16_t plan_id;
    uint16_t action_index;
    uint16_t n_actions;
    const uint8_t *actions;
    uint8_t packed;
} mb_message_t;

typedef struct {
    uint8_t code; /* mb_event_code */
    int32_t args[MB_EVENT_ARGS];
} mb_event_t;

/* mazebot_lab.robot.supervisor.ControllerState */
typedef struct {
    uint8_t operation;
    uint8_t resume_operation;
    uint8_t turn_action;
    uint8_t turn_started;
    uint8_t plan_requested;
    uint8_t posts_seen;
    uint16_t plan_id;
    uint16_t plan_length;
    uint16_t settle_ticks;
    uint16_t quiet_ticks; /* saturates at 65535 */
    int32_t action_index; /* -1: a new plan starts in the next cell */
    int32_t turn_seen_left;
    int32_t turn_seen_right;
    int32_t reset_left;
    int32_t reset_right;
    int32_t exit_start_sum;
    int32_t first_post_left;
    int32_t first_post_right;
    int32_t left_post_sum;  /* left + right totals when the dip first showed the left post */
    int32_t right_post_sum; /* ... the right post */
    int16_t correction_ticks; /* heading correction still to drive: > 0 TL, < 0 TR */
    uint8_t plan[MB_PLAN_CAPACITY];
} mb_state_t;

/* mazebot_lab.robot.supervisor.TickOutput */
typedef struct {
    mb_command_t command;
    uint8_t operation;
    uint8_t decision;     /* mb_decision */
    int16_t action_code;  /* -1: none */
    int32_t action_index;
    int32_t enc_left_since_reset;
    int32_t enc_right_since_reset;
    uint8_t n_events;
    uint8_t n_outbox;
    mb_event_t events[MB_MAX_EVENTS];
    mb_message_t outbox[MB_MAX_OUTBOX];
} mb_output_t;

#endif
