/* The robot's end of the link (docs/link_protocol.md, "The robot's end";
 * mazebot_lab/link/robot_link.py line for line).
 *
 * mb_link_rx takes each received byte with the time in ms; at each control tick
 * mb_link_take hands the supervisor the host message that is complete (a plan assembled
 * from its chunks, packed two codes to a byte), mb_link_hold says whether the motors must
 * stand (a host stop, or the watchdog: no frame from the host for longer than watchdog_ms),
 * and mb_link_tx writes the tick's frames: acknowledgements, the hello reply, the
 * controller's messages (reliably, one in flight), its events, telemetry when due and when
 * it fits the budget, else a heartbeat now and then. */
#ifndef MB_LINK_H
#define MB_LINK_H

#include "mb_codec.h"
#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MB_FIRMWARE_MAJOR 1
#define MB_FIRMWARE_MINOR 0
#define MB_PROTOCOL_VERSION 1
#define MB_LINK_MAX_ACKS 4
#define MB_LINK_MAX_RELIABLE 4
#define MB_LINK_MAX_EVENTS 3
#define MB_LINK_EVENT_ARGS 3
#define MB_TELEMETRY_BYTES 37
#define MB_TELEMETRY_WIRE (MB_TELEMETRY_BYTES + 7)

enum mb_ack_status { MB_ACK_ACCEPTED = 0, MB_ACK_DUPLICATE = 1, MB_ACK_REJECTED = 2 };
/* The link's own event codes (mazebot_lab.link.messages). */
enum mb_link_event {
    MB_LEV_WATCHDOG_STOP = 100,
    MB_LEV_WATCHDOG_CLEAR = 101,
    MB_LEV_HOST_STOP = 102,
    MB_LEV_PLAN_CHUNK_REJECTED = 103
};
/* Counters: indices of mb_link_t.counts (robot_link.py's COUNTS names). */
enum mb_link_count {
    MB_LC_FRAMES_IN = 0,
    MB_LC_WRONG_DIRECTION,
    MB_LC_MALFORMED,
    MB_LC_DUPLICATES,
    MB_LC_BUSY,
    MB_LC_REJECTED,
    MB_LC_STALE_ACKS,
    MB_LC_ACKS_LOST,
    MB_LC_EVENTS_LOST,
    MB_LC_OUTBOX_LOST,
    MB_LC_RESENDS,
    MB_LC_GAVE_UP,
    MB_LC_TELEMETRY_SENT,
    MB_LC_TELEMETRY_DEFERRED,
    MB_LC_WATCHDOG_STOPS,
    MB_N_LINK_COUNTS
};

typedef struct {
    uint32_t tables_hash;
    uint16_t watchdog_ms;  /* 0: no watchdog */
    uint16_t tx_budget;    /* bytes the link carries in one control tick */
    uint16_t heartbeat_ms; /* 0: none */
    uint16_t resend_ms;
    uint8_t telemetry_every; /* control ticks per telemetry frame; 0: none */
    uint8_t max_resends;     /* 0: never give up */
} mb_link_params_t;

typedef struct {
    uint8_t type; /* MB_T_PLAN_REQUEST, MB_T_PLAN_FINISHED or MB_T_STOPPED */
    uint8_t reason;
    uint16_t plan_id;
    uint16_t action_index;
} mb_link_msg_t;

typedef struct {
    uint8_t code;
    uint8_t n;
    int32_t args[MB_LINK_EVENT_ARGS];
} mb_link_ev_t;

typedef struct {
    mb_decoder_t decoder;
    const mb_link_params_t *params;
    uint16_t counts[MB_N_LINK_COUNTS]; /* saturating */
    uint32_t last_rx_ms;
    uint32_t last_tx_ms;
    uint8_t rx_last_seq; /* the host's last reliable frame taken; 0: none yet */
    uint8_t heard;
    uint8_t watchdog;
    uint8_t host_stop;
    uint8_t hello_pending;
    uint8_t n_acks;
    uint8_t ack_seq[MB_LINK_MAX_ACKS];
    uint8_t ack_status[MB_LINK_MAX_ACKS];
    uint8_t n_events;
    mb_link_ev_t events[MB_LINK_MAX_EVENTS];
    /* the plan being assembled, then waiting for the tick */
    uint8_t assembling;
    uint16_t plan_id;
    uint16_t plan_total;
    uint16_t plan_received;
    uint8_t codes[(MB_PLAN_CAPACITY + 1) / 2];
    uint8_t waiting; /* the mb_kind waiting for the tick, 0: none */
    uint16_t waiting_plan_id;
    /* reliable messages to the host */
    uint8_t tx_seq;
    uint8_t n_queue;
    mb_link_msg_t queue[MB_LINK_MAX_RELIABLE];
    uint8_t in_flight;
    uint8_t flight_seq;
    uint8_t flight_resends;
    uint32_t flight_sent_ms;
    mb_link_msg_t flight;
    uint16_t tick;
    uint8_t since_telemetry;
} mb_link_t;

/* Where mb_link_tx puts each frame: ``write(ctx, frame, n)``. */
typedef void (*mb_write_fn)(void *ctx, const uint8_t *frame, uint8_t n);

/* FNV-1a of the parameters' canonical bytes (mazebot_lab/link/tables_hash.py). */
uint32_t mb_params_hash(const mb_params_t *p);
void mb_link_init(mb_link_t *l, const mb_link_params_t *params);
void mb_link_rx(mb_link_t *l, uint8_t byte, uint32_t now_ms);
/* 1 when a host message waits for this tick: then it is in ``*m`` (a plan's codes point
 * into the link's buffer, packed; use them before the next mb_link_rx). */
uint8_t mb_link_take(mb_link_t *l, mb_message_t *m);
uint8_t mb_link_hold(mb_link_t *l, uint32_t now_ms);
/* The tick's frames, given the controller's output and frame, the time and the bytes still
 * waiting in the send buffer; returns the bytes written. */
uint16_t mb_link_tx(mb_link_t *l, const mb_output_t *out, const mb_frame_t *f, uint32_t now_ms,
                    uint16_t backlog, mb_write_fn write, void *ctx);

#ifdef __cplusplus
}
#endif

#endif
