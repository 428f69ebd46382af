/* The robot's main loop: the drivers, the control core and the link, wired.
 *
 * Every pass: poll the encoders, cut a wheel that reached its pulse limit, take link
 * bytes. Every MB_CONTROL_PERIOD_MS (50 ms, the sensors' 20 Hz): read the reflective
 * sensors and the magnetometer, run one control tick on that frame and the waiting host
 * message, stop the motors instead when the link holds them (a host stop, or the watchdog:
 * the host unheard for longer than its watchdog_ms), drive the command, send the tick's
 * frames (acknowledgements, messages, events, telemetry). */
#include "config.h"
#include "encoders.h"
#include "hmc5883l.h"
#include "link_serial.h"
#include "mb_executive.h"
#include "mb_params.h"
#include "motors.h"
#include "qtr_rc.h"
#include "mb_supervisor.h"
#include "tables.h"

static encoders_t encoders;
static mb_link_t link;
static mb_link_params_t link_params = MB_LINK_PARAMS_INIT;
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
    link_params.tables_hash = mb_params_hash(&mb_robot_params); /* the handshake's */
    link_begin(&link, &link_params);
    mb_init(&state);
    out.command.stop_left_at = out.command.stop_right_at = out.command.stop_sum_at = MB_NO_LIMIT;
    next_tick_ms = millis();
}

void loop()
{
    mb_message_t message;
    uint32_t now;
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
    if (mb_link_take(&link, &message)) {
        mb_receive(&state, &mb_robot_params, &frame, &message, &out);
    }
    mb_run(&state, &mb_robot_params, &frame, &out);
    now = millis();
    if (mb_link_hold(&link, now)) {
        out.command = MB_STOP_COMMAND;
    }
    motors_apply(&out.command, &encoders);
    mb_link_tx(&link, &out, &frame, now, link_backlog(), link_write, 0);
}
