#include "mb_link.h"

static const uint8_t EVENT_ARITY[8] = {5, 2, 2, 3, 2, 1, 3, 2}; /* mb_event_code */

/* ------------------------------------------------------------------ the tables hash */

static uint32_t fnv(uint32_t h, uint32_t value, uint8_t bytes)
{
    uint8_t i;
    for (i = 0; i < bytes; i++) {
        h = (h ^ (uint8_t)(value >> (8 * i))) * 0x01000193UL;
    }
    return h;
}

static uint32_t fnv8s(uint32_t h, const uint8_t *v, uint8_t n)
{
    uint8_t i;
    for (i = 0; i < n; i++) {
        h = fnv(h, v[i], 1);
    }
    return h;
}

static uint32_t fnv16s(uint32_t h, const uint16_t *v, uint8_t n)
{
    uint8_t i;
    for (i = 0; i < n; i++) {
        h = fnv(h, v[i], 2);
    }
    return h;
}

uint32_t mb_params_hash(const mb_params_t *p)
{
    uint32_t h = 0x811C9DC5UL;
    h = fnv8s(h, &p->turn_duty[0][0], MB_N_ACTIONS * 2);
    h = fnv8s(h, &p->turn_dir[0][0], MB_N_ACTIONS * 2);
    h = fnv16s(h, &p->turn_pulses[0][0], MB_N_ACTIONS * 2);
    h = fnv(h, p->n_left_bins, 1);
    h = fnv(h, p->n_right_bins, 1);
    h = fnv16s(h, p->left_bin_high_us, MB_MAX_BINS);
    h = fnv16s(h, p->right_bin_high_us, MB_MAX_BINS);
    h = fnv8s(h, &p->decision[0][0], MB_MAX_BINS * MB_MAX_BINS);
    h = fnv8s(h, &p->linear_duty[0][0], MB_N_DECISIONS * 2);
    h = fnv8s(h, p->forward_dir, 2);
    h = fnv(h, p->front_stop_us, 2);
    h = fnv(h, p->entrance_pulses, 2);
    h = fnv(h, p->plan_request_pulses, 2);
    h = fnv(h, (uint16_t)p->y_below_uT, 2);
    h = fnv16s(h, p->post_left_us, 2);
    h = fnv16s(h, p->post_right_us, 2);
    h = fnv(h, p->strategy, 1);
    h = fnv(h, p->within_dip, 1);
    h = fnv(h, p->at_midpoint, 1);
    h = fnv(h, (uint16_t)p->z_above_uT, 2);
    h = fnv(h, p->min_pulses_between_borders, 2);
    h = fnv(h, p->turn_settle_ticks, 2);
    h = fnv(h, p->turn_settle_quiet_ticks, 2);
    h = fnv(h, p->hold_at_borders, 1);
    h = fnv(h, (uint16_t)p->hold_below_uT, 2);
    h = fnv(h, p->correction_q8, 2);
    h = fnv(h, p->max_correction_ticks, 2);
    return h;
}

/* ------------------------------------------------------------------ receiving */

static void count(mb_link_t *l, uint8_t which)
{
    if (l->counts[which] < UINT16_MAX) {
        l->counts[which]++;
    }
}

void mb_link_init(mb_link_t *l, const mb_link_params_t *params)
{
    uint16_t i;
    uint8_t *bytes = (uint8_t *)l;
    for (i = 0; i < sizeof(*l); i++) {
        bytes[i] = 0;
    }
    mb_decoder_init(&l->decoder);
    l->params = params;
    l->hello_pending = 1; /* a robot announces itself at power-on */
}

static int32_t clip_ms(uint32_t ms)
{
    return ms > 0x7FFFFFFFUL ? 0x7FFFFFFFL : (int32_t)ms;
}

static void link_event(mb_link_t *l, uint8_t code, uint8_t n, int32_t a0, int32_t a1, int32_t a2)
{
    mb_link_ev_t *e;
    if (l->n_events >= MB_LINK_MAX_EVENTS) {
        count(l, MB_LC_EVENTS_LOST);
        return;
    }
    e = &l->events[l->n_events++];
    e->code = code;
    e->n = n;
    e->args[0] = a0;
    e->args[1] = a1;
    e->args[2] = a2;
}

static void ack(mb_link_t *l, uint8_t seq, uint8_t status)
{
    if (l->n_acks >= MB_LINK_MAX_ACKS) {
        count(l, MB_LC_ACKS_LOST);
        return;
    }
    l->ack_seq[l->n_acks] = seq;
    l->ack_status[l->n_acks] = status;
    l->n_acks++;
}

static uint8_t on_chunk(mb_link_t *l, const mb_host_frame_t *f)
{
    uint8_t i, code;
    uint16_t at;
    if (f->offset == 0) {
        l->assembling = 1;
        l->plan_id = f->plan_id;
        l->plan_total = f->total;
        l->plan_received = 0;
    }
    if (!l->assembling || f->plan_id != l->plan_id || f->total != l->plan_total ||
        f->offset != l->plan_received || f->total > MB_PLAN_CAPACITY) {
        l->assembling = 0;
        count(l, MB_LC_REJECTED);
        link_event(l, MB_LEV_PLAN_CHUNK_REJECTED, 3, f->plan_id, f->total, f->offset);
        return 0;
    }
    for (i = 0; i < f->value; i++) {
        code = (uint8_t)((f->codes[i >> 1] >> ((i & 1u) * 4u)) & 15u);
        at = (uint16_t)(f->offset + i);
        if (at & 1u) {
            l->codes[at >> 1] = (uint8_t)((l->codes[at >> 1] & 0x0Fu) | (code << 4));
        } else {
            l->codes[at >> 1] = (uint8_t)((l->codes[at >> 1] & 0xF0u) | code);
        }
    }
    l->plan_received = (uint16_t)(l->plan_received + f->value);
    if (l->plan_received == l->plan_total) {
        l->assembling = 0;
        l->host_stop = 0;
        l->waiting = MB_MSG_PLAN;
        l->waiting_plan_id = l->plan_id;
    }
    return 1;
}

static void on_frame(mb_link_t *l, const mb_host_frame_t *f)
{
    count(l, MB_LC_FRAMES_IN);
    if (f->type == MB_T_HEARTBEAT) {
        return;
    }
    if (f->type == MB_T_ACK) {
        if (l->in_flight && f->value == l->flight_seq) {
            l->in_flight = 0;
        } else {
            count(l, MB_LC_STALE_ACKS);
        }
        return;
    }
    if (f->type == MB_T_HELLO) {
        l->rx_last_seq = 0;
        l->assembling = 0;
        l->hello_pending = 1;
        return;
    }
    if (f->seq == 0) { /* a reliable kind without a sequence number */
        count(l, MB_LC_MALFORMED);
        return;
    }
    if (f->seq == l->rx_last_seq) {
        count(l, MB_LC_DUPLICATES);
        ack(l, f->seq, MB_ACK_DUPLICATE);
        return;
    }
    if (l->waiting && f->type != MB_T_STOP) {
        count(l, MB_LC_BUSY); /* no ack: the host sends it again */
        return;
    }
    l->rx_last_seq = f->seq;
    switch (f->type) {
    case MB_T_STOP:
        l->host_stop = 1;
        link_event(l, MB_LEV_HOST_STOP, 0, 0, 0, 0);
        ack(l, f->seq, MB_ACK_ACCEPTED);
        break;
    case MB_T_NO_CHANGE:
        l->waiting = MB_MSG_NO_CHANGE;
        l->waiting_plan_id = f->plan_id;
        ack(l, f->seq, MB_ACK_ACCEPTED);
        break;
    case MB_T_RESUME:
        l->host_stop = 0;
        l->waiting = MB_MSG_RESUME;
        ack(l, f->seq, MB_ACK_ACCEPTED);
        break;
    case MB_T_PLAN_CHUNK:
        ack(l, f->seq, on_chunk(l, f) ? MB_ACK_ACCEPTED : MB_ACK_REJECTED);
        break;
    default:
        break;
    }
}

void mb_link_rx(mb_link_t *l, uint8_t byte, uint32_t now_ms)
{
    mb_host_frame_t f;
    if (!mb_decoder_feed(&l->decoder, byte)) {
        return;
    }
    if (!mb_is_host_type(l->decoder.body[2])) {
        count(l, MB_LC_WRONG_DIRECTION);
        return;
    }
    if (!mb_parse_host(l->decoder.body, &f)) {
        count(l, MB_LC_MALFORMED);
        return;
    }
    if (l->watchdog) {
        l->watchdog = 0;
        link_event(l, MB_LEV_WATCHDOG_CLEAR, 1, clip_ms(now_ms - l->last_rx_ms), 0, 0);
    }
    l->heard = 1;
    l->last_rx_ms = now_ms;
    on_frame(l, &f);
}

/* ------------------------------------------------------------------ the tick */

uint8_t mb_link_take(mb_link_t *l, mb_message_t *m)
{
    if (!l->waiting) {
        return 0;
    }
    m->kind = l->waiting;
    m->reason = 0;
    m->plan_id = l->waiting_plan_id;
    m->action_index = 0;
    m->n_actions = 0;
    m->actions = 0;
    m->packed = 0;
    if (l->waiting == MB_MSG_PLAN) {
        m->n_actions = l->plan_total;
        m->actions = l->codes;
        m->packed = 1;
    }
    l->waiting = 0;
    return 1;
}

uint8_t mb_link_hold(mb_link_t *l, uint32_t now_ms)
{
    uint32_t silence = now_ms - l->last_rx_ms;
    if (l->heard && l->params->watchdog_ms && !l->watchdog &&
        silence > l->params->watchdog_ms) {
        l->watchdog = 1;
        count(l, MB_LC_WATCHDOG_STOPS);
        link_event(l, MB_LEV_WATCHDOG_STOP, 1, clip_ms(silence), 0, 0);
    }
    return l->host_stop || l->watchdog;
}

typedef struct {
    mb_write_fn write;
    void *ctx;
    uint16_t n;
} sink_t;

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, (uint16_t)(v & 0xFFFFu));
    put16(p + 2, (uint16_t)(v >> 16));
}

static void send(sink_t *s, uint8_t seq, uint8_t type, const uint8_t *payload, uint8_t n)
{
    uint8_t wire[MB_MAX_WIRE];
    uint8_t length = (uint8_t)mb_encode_frame(seq, type, payload, n, wire, sizeof(wire));
    if (length) {
        s->write(s->ctx, wire, length);
        s->n = (uint16_t)(s->n + length);
    }
}

static void send_reliable(sink_t *s, uint8_t seq, const mb_link_msg_t *m)
{
    uint8_t p[5];
    put16(p, m->plan_id);
    put16(p + 2, m->action_index);
    p[4] = m->reason;
    if (m->type == MB_T_PLAN_REQUEST) {
        send(s, seq, m->type, p, 4);
    } else if (m->type == MB_T_PLAN_FINISHED) {
        send(s, seq, m->type, p, 5);
    } else {
        send(s, seq, m->type, &p[4], 1);
    }
}

static void send_event(sink_t *s, uint8_t code, uint8_t n, const int32_t *args)
{
    uint8_t p[2 + 4 * MB_EVENT_ARGS];
    uint8_t i;
    p[0] = code;
    p[1] = n;
    for (i = 0; i < n; i++) {
        put32(&p[2 + 4 * i], (uint32_t)args[i]);
    }
    send(s, 0, MB_T_EVENT, p, (uint8_t)(2 + 4 * n));
}

static int16_t clip16(int32_t v)
{
    return v < -32768L ? (int16_t)-32768 : v > 32767L ? (int16_t)32767 : (int16_t)v;
}

static void send_telemetry(mb_link_t *l, sink_t *s, const mb_output_t *out, const mb_frame_t *f)
{
    uint8_t p[MB_TELEMETRY_BYTES];
    uint8_t held = l->host_stop || l->watchdog, i;
    put16(p, l->tick);
    for (i = 0; i < 4; i++) {
        put16(&p[2 + 2 * i], f->td_us[i]);
    }
    for (i = 0; i < 3; i++) {
        put16(&p[10 + 2 * i], (uint16_t)f->mag_uT[i]);
    }
    put32(&p[16], (uint32_t)f->enc_left);
    put32(&p[20], (uint32_t)f->enc_right);
    p[24] = out->operation;
    put16(&p[25], (uint16_t)clip16(out->action_index));
    p[27] = (uint8_t)(int8_t)out->action_code;
    p[28] = out->decision;
    p[29] = held ? 0 : out->command.duty_left;
    p[30] = held ? 0 : out->command.duty_right;
    p[31] = (uint8_t)((out->command.dir_left & 1u) | ((out->command.dir_right & 1u) << 1));
    put16(&p[32], (uint16_t)clip16(out->enc_left_since_reset));
    put16(&p[34], (uint16_t)clip16(out->enc_right_since_reset));
    p[36] = l->since_telemetry;
    send(s, 0, MB_T_TELEMETRY, p, MB_TELEMETRY_BYTES);
}

uint16_t mb_link_tx(mb_link_t *l, const mb_output_t *out, const mb_frame_t *f, uint32_t now_ms,
                    uint16_t backlog, mb_write_fn write, void *ctx)
{
    const mb_link_params_t *p = l->params;
    sink_t s;
    uint8_t i, every = p->telemetry_every;
    s.write = write;
    s.ctx = ctx;
    s.n = 0;
    for (i = 0; i < out->n_outbox; i++) {
        const mb_message_t *m = &out->outbox[i];
        mb_link_msg_t *q;
        if (l->n_queue >= MB_LINK_MAX_RELIABLE) {
            count(l, MB_LC_OUTBOX_LOST);
            continue;
        }
        q = &l->queue[l->n_queue++];
        q->type = m->kind == MB_MSG_PLAN_REQUEST    ? MB_T_PLAN_REQUEST
                  : m->kind == MB_MSG_PLAN_FINISHED ? MB_T_PLAN_FINISHED
                                                    : MB_T_STOPPED;
        q->reason = m->reason;
        q->plan_id = m->plan_id;
        q->action_index = m->action_index;
    }
    for (i = 0; i < l->n_acks; i++) {
        uint8_t a[2];
        a[0] = l->ack_seq[i];
        a[1] = l->ack_status[i];
        send(&s, 0, MB_T_ACK, a, 2);
    }
    l->n_acks = 0;
    if (l->hello_pending) {
        uint8_t h[10];
        l->hello_pending = 0;
        h[0] = MB_PROTOCOL_VERSION;
        h[1] = MB_FIRMWARE_MAJOR;
        h[2] = MB_FIRMWARE_MINOR;
        put32(&h[3], p->tables_hash);
        put16(&h[7], MB_PLAN_CAPACITY);
        h[9] = l->tx_seq;
        send(&s, 0, MB_T_HELLO_REPLY, h, 10);
    }
    if (l->in_flight && now_ms - l->flight_sent_ms >= p->resend_ms) {
        if (p->max_resends && l->flight_resends >= p->max_resends) {
            count(l, MB_LC_GAVE_UP);
            l->in_flight = 0;
        } else {
            l->flight_resends++;
            l->flight_sent_ms = now_ms;
            count(l, MB_LC_RESENDS);
            send_reliable(&s, l->flight_seq, &l->flight);
        }
    }
    if (!l->in_flight && l->n_queue) {
        l->flight = l->queue[0];
        for (i = 1; i < l->n_queue; i++) {
            l->queue[i - 1] = l->queue[i];
        }
        l->n_queue--;
        l->tx_seq = (uint8_t)(l->tx_seq % 255u + 1u);
        l->flight_seq = l->tx_seq;
        l->flight_resends = 0;
        l->flight_sent_ms = now_ms;
        l->in_flight = 1;
        send_reliable(&s, l->flight_seq, &l->flight);
    }
    for (i = 0; i < out->n_events; i++) {
        const mb_event_t *e = &out->events[i];
        send_event(&s, e->code, e->code < 8 ? EVENT_ARITY[e->code] : 0, e->args);
    }
    for (i = 0; i < l->n_events; i++) {
        send_event(&s, l->events[i].code, l->events[i].n, l->events[i].args);
    }
    l->n_events = 0;
    if (every && l->since_telemetry + 1 >= every) {
        if ((uint32_t)backlog + s.n + MB_TELEMETRY_WIRE <= p->tx_budget) {
            send_telemetry(l, &s, out, f);
            count(l, MB_LC_TELEMETRY_SENT);
            l->since_telemetry = 0;
        } else {
            count(l, MB_LC_TELEMETRY_DEFERRED);
            if (l->since_telemetry < 255) {
                l->since_telemetry++;
            }
        }
    } else if (l->since_telemetry < 255) {
        l->since_telemetry++;
    }
    if (!s.n && p->heartbeat_ms && now_ms - l->last_tx_ms >= p->heartbeat_ms) {
        send(&s, 0, MB_T_HEARTBEAT, 0, 0);
    }
    if (s.n) {
        l->last_tx_ms = now_ms;
    }
    l->tick++;
    return s.n;
}
