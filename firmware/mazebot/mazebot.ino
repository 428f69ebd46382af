/* The robot's main loop: the drivers and the control core, wired.
 *
 * Every pass: poll the encoders, cut a wheel that reached its pulse limit, take link
 * bytes. Every MB_CONTROL_PERIOD_MS (50 ms, the sensors' 20 Hz): read the reflective
 * sensors and the magnetometer, run one control tick on that frame and the waiting host
 * message, drive its command, send its messages. */
#include "config.h"
#include "encoders.h"
#include "hmc5883l.h"
#include "link_serial.h"
#include "mb_params.h"
#include "motors.h"
#include "qtr_rc.h"
#include "mb_supervisor.h"
#include "tables.h"

static encoders_t encoders;
static link_t link;
static mb_state_t state;
static mb_output_t out;
static mb_frame_t frame;
static uint32_t next_tick_ms;

static void poll_encoders(void)
{
    encoders_poll(&encoders);
    motors_enforce(&out.command, &encoders);
}

void setup()
{
    encoders_begin(&encoders);
    motors_begin();
    qtr_begin();
    hmc5883l_begin(); /* without it y never dips: no border is seen and the host replans */
    link_begin(&link);
    mb_init(&state);
    out.command.stop_left_at = out.command.stop_right_at = out.command.stop_sum_at = MB_NO_LIMIT;
    next_tick_ms = millis();
}

void loop()
{
    const mb_message_t *message;
    poll_encoders();
    link_poll(&link);
    if ((int32_t)(millis() - next_tick_ms) < 0) {
        return;
    }
    next_tick_ms += MB_CONTROL_PERIOD_MS;
    qtr_read(frame.td_us, poll_encoders);
    hmc5883l_read(frame.mag_uT);
    poll_encoders();
    frame.enc_left = encoders.left;
    frame.enc_right = encoders.right;
    mb_tick_begin(&out);
    message = link_message(&link);
    if (message) {
        mb_receive(&state, &mb_robot_params, &frame, message, &out);
        link_taken(&link);
    }
    mb_run(&state, &mb_robot_params, &frame, &out);
    motors_apply(&out.command, &encoders);
    link_send(out.outbox, out.n_outbox);
}
