#include "mb_codec.h"

static const char HEX[] = "0123456789ABCDEF";

void mb_decoder_init(mb_decoder_t *d)
{
    uint8_t i;
    d->length = 0;
    d->in_frame = 0;
    d->skipped_bytes = 0;
    for (i = 0; i < MB_N_DROPS; i++) {
        d->dropped[i] = 0;
    }
}

static void drop(mb_decoder_t *d, uint8_t reason)
{
    if (d->dropped[reason] < UINT16_MAX) {
        d->dropped[reason]++;
    }
    d->length = 0;
    d->in_frame = 0;
}

static int8_t hex_value(uint8_t c)
{
    if (c >= '0' && c <= '9') {
        return (int8_t)(c - '0');
    }
    if (c >= 'A' && c <= 'F') {
        return (int8_t)(c - 'A' + 10);
    }
    return -1;
}

/* A canonical decimal 0..65535 (no sign, no leading zero) in [start, end). */
static uint8_t parse_uint16(const uint8_t *s, uint16_t start, uint16_t end, uint16_t *value)
{
    uint32_t v = 0;
    uint16_t i;
    if (end <= start || end - start > 5 || (end - start > 1 && s[start] == '0')) {
        return 0;
    }
    for (i = start; i < end; i++) {
        if (s[i] < '0' || s[i] > '9') {
            return 0;
        }
        v = v * 10u + (uint32_t)(s[i] - '0');
    }
    if (v > 65535u) {
        return 0;
    }
    *value = (uint16_t)v;
    return 1;
}

/* The message in line[1, end) (the body between '$' and '*'); 0 if it is none. */
static uint8_t parse_body(uint8_t *line, uint16_t end, mb_message_t *m)
{
    uint16_t starts[4], ends[4];
    uint8_t n = 0; /* fields after the kind */
    uint16_t i, field_start;
    uint8_t kind;
    /* The kind is everything up to the first ',' and must be one letter. */
    for (i = 1; i < end && line[i] != ','; i++) {
    }
    if (i != 2) {
        return 0;
    }
    kind = line[1];
    field_start = 3;
    if (i < end) {
        for (i = 3; i <= end; i++) {
            if (i == end || line[i] == ',') {
                if (n == 4) {
                    return 0;
                }
                starts[n] = field_start;
                ends[n] = i;
                n++;
                field_start = (uint16_t)(i + 1);
            }
        }
    }
    m->kind = kind;
    m->reason = 0;
    m->plan_id = 0;
    m->action_index = 0;
    m->n_actions = 0;
    m->actions = 0;
    switch (kind) {
    case MB_MSG_PLAN:
        if (n != 2 || !parse_uint16(line, starts[0], ends[0], &m->plan_id) || ends[1] == starts[1]) {
            return 0;
        }
        for (i = starts[1]; i < ends[1]; i++) {
            if (line[i] < '0' || line[i] > '4') {
                return 0;
            }
            line[i] = (uint8_t)(line[i] - '0');
        }
        m->n_actions = (uint16_t)(ends[1] - starts[1]);
        m->actions = &line[starts[1]];
        return 1;
    case MB_MSG_NO_CHANGE:
        return n == 1 && parse_uint16(line, starts[0], ends[0], &m->plan_id);
    case MB_MSG_RESUME:
        return n == 0;
    case MB_MSG_PLAN_REQUEST:
        return n == 2 && parse_uint16(line, starts[0], ends[0], &m->plan_id) &&
               parse_uint16(line, starts[1], ends[1], &m->action_index);
    case MB_MSG_PLAN_FINISHED:
        if (n != 3 || ends[2] - starts[2] != 1) {
            return 0;
        }
        if (line[starts[2]] == 'S') {
            m->reason = MB_FINISH_STOP;
        } else if (line[starts[2]] == 'E') {
            m->reason = MB_FINISH_ACTIONS_RAN_OUT;
        } else {
            return 0;
        }
        return parse_uint16(line, starts[0], ends[0], &m->plan_id) &&
               parse_uint16(line, starts[1], ends[1], &m->action_index);
    case MB_MSG_STOPPED:
        m->reason = MB_STOP_FRONT;
        return n == 1 && ends[0] - starts[0] == 1 && line[starts[0]] == 'F';
    default:
        return 0;
    }
}

static uint8_t finish(mb_decoder_t *d, mb_message_t *m)
{
    uint8_t *line = d->line;
    uint16_t n = d->length;
    uint16_t i;
    uint8_t sum = 0;
    int8_t high, low;
    if (n > 0 && line[n - 1] == '\r') {
        n--;
    }
    if (n < 4 || line[n - 3] != '*') {
        drop(d, MB_DROP_NO_CHECKSUM);
        return 0;
    }
    high = hex_value(line[n - 2]);
    low = hex_value(line[n - 1]);
    if (high < 0 || low < 0) {
        drop(d, MB_DROP_BAD_CHECKSUM);
        return 0;
    }
    for (i = 1; i < n - 3; i++) {
        sum ^= line[i];
    }
    if (sum != (uint8_t)((high << 4) | low)) {
        drop(d, MB_DROP_BAD_CHECKSUM);
        return 0;
    }
    if (!parse_body(line, (uint16_t)(n - 3), m)) {
        drop(d, MB_DROP_MALFORMED);
        return 0;
    }
    d->length = 0;
    d->in_frame = 0;
    return 1;
}

uint8_t mb_decoder_feed(mb_decoder_t *d, uint8_t byte, mb_message_t *m)
{
    if (byte == '$') { /* '$' always starts a frame, whatever came before */
        if (d->in_frame) {
            drop(d, MB_DROP_TRUNCATED);
        }
        d->line[0] = byte;
        d->length = 1;
        d->in_frame = 1;
    } else if (!d->in_frame) {
        if (d->skipped_bytes < UINT32_MAX) {
            d->skipped_bytes++;
        }
    } else if (byte == '\n') {
        return finish(d, m);
    } else if (d->length + 1 >= MB_MAX_FRAME_BYTES) { /* no room left for the '\n' */
        drop(d, MB_DROP_OVERSIZE);
    } else {
        d->line[d->length++] = byte;
    }
    return 0;
}

/* Appends to a bounded buffer; ``*n`` past ``capacity`` marks an overflow. */
static void put(uint8_t *out, size_t capacity, size_t *n, uint8_t c)
{
    if (*n < capacity) {
        out[*n] = c;
    }
    (*n)++;
}

static void put_uint(uint8_t *out, size_t capacity, size_t *n, uint16_t value)
{
    char digits[5];
    uint8_t k = 0;
    do {
        digits[k++] = (char)('0' + value % 10u);
        value /= 10u;
    } while (value);
    while (k) {
        put(out, capacity, n, (uint8_t)digits[--k]);
    }
}

size_t mb_encode(const mb_message_t *m, uint8_t *out, size_t capacity)
{
    size_t n = 0, i;
    uint8_t sum = 0;
    put(out, capacity, &n, '$');
    put(out, capacity, &n, m->kind);
    switch (m->kind) {
    case MB_MSG_PLAN:
        if (m->n_actions == 0 || m->n_actions > MB_PLAN_CAPACITY) {
            return 0;
        }
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->plan_id);
        put(out, capacity, &n, ',');
        for (i = 0; i < m->n_actions; i++) {
            if (m->actions[i] > MB_STOP) {
                return 0;
            }
            put(out, capacity, &n, (uint8_t)('0' + m->actions[i]));
        }
        break;
    case MB_MSG_NO_CHANGE:
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->plan_id);
        break;
    case MB_MSG_RESUME:
        break;
    case MB_MSG_PLAN_REQUEST:
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->plan_id);
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->action_index);
        break;
    case MB_MSG_PLAN_FINISHED:
        if (m->reason > MB_FINISH_ACTIONS_RAN_OUT) {
            return 0;
        }
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->plan_id);
        put(out, capacity, &n, ',');
        put_uint(out, capacity, &n, m->action_index);
        put(out, capacity, &n, ',');
        put(out, capacity, &n, m->reason == MB_FINISH_STOP ? 'S' : 'E');
        break;
    case MB_MSG_STOPPED:
        if (m->reason != MB_STOP_FRONT) {
            return 0;
        }
        put(out, capacity, &n, ',');
        put(out, capacity, &n, 'F');
        break;
    default:
        return 0;
    }
    if (n > capacity) {
        return 0;
    }
    for (i = 1; i < n; i++) {
        sum ^= out[i];
    }
    put(out, capacity, &n, '*');
    put(out, capacity, &n, (uint8_t)HEX[sum >> 4]);
    put(out, capacity, &n, (uint8_t)HEX[sum & 15u]);
    put(out, capacity, &n, '\n');
    return n > capacity ? 0 : n;
}
