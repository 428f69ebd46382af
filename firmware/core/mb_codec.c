#include "mb_codec.h"

uint16_t mb_crc16(const uint8_t *data, uint8_t n)
{
    uint16_t crc = 0xFFFFu;
    uint8_t i, bit;
    for (i = 0; i < n; i++) {
        crc ^= (uint16_t)((uint16_t)data[i] << 8);
        for (bit = 0; bit < 8; bit++) {
            crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
        }
    }
    return crc;
}

static void reset(mb_decoder_t *d)
{
    d->length = 0;
    d->encoded = 0;
    d->remaining = 0;
    d->code = 0;
}

void mb_decoder_init(mb_decoder_t *d)
{
    uint8_t i;
    reset(d);
    d->discarding = 0;
    d->frames = 0;
    for (i = 0; i < MB_N_DROPS; i++) {
        d->dropped[i] = 0;
    }
}

static void drop(mb_decoder_t *d, uint8_t reason)
{
    if (d->dropped[reason] < UINT16_MAX) {
        d->dropped[reason]++;
    }
    reset(d);
}

static uint8_t finish(mb_decoder_t *d)
{
    uint8_t n = d->length;
    uint16_t crc;
    if (n < 5) {
        drop(d, MB_DROP_SHORT);
        return 0;
    }
    if (d->body[0] != (uint8_t)(n - 5)) {
        drop(d, MB_DROP_LENGTH);
        return 0;
    }
    crc = mb_crc16(d->body, (uint8_t)(n - 2));
    if ((uint8_t)(crc & 0xFFu) != d->body[n - 2] || (uint8_t)(crc >> 8) != d->body[n - 1]) {
        drop(d, MB_DROP_CRC);
        return 0;
    }
    reset(d); /* the body stays readable until the next byte */
    d->frames++;
    return 1;
}

uint8_t mb_decoder_feed(mb_decoder_t *d, uint8_t byte)
{
    if (byte == 0) {
        if (d->discarding) {
            d->discarding = 0;
            reset(d);
            return 0;
        }
        if (d->encoded == 0) {
            return 0; /* an empty frame */
        }
        if (d->remaining) {
            drop(d, MB_DROP_COBS);
            return 0;
        }
        return finish(d);
    }
    if (d->discarding) {
        return 0;
    }
    if (d->encoded >= MB_MAX_ENCODED) {
        drop(d, MB_DROP_OVERSIZE);
        d->discarding = 1;
        return 0;
    }
    d->encoded++;
    if (d->remaining == 0) { /* a code byte */
        if (d->encoded > 1 && d->code != 255) {
            d->body[d->length++] = 0;
        }
        d->code = byte;
        d->remaining = (uint8_t)(byte - 1);
    } else {
        d->body[d->length++] = byte;
        d->remaining--;
    }
    return 0;
}

uint8_t mb_is_host_type(uint8_t type)
{
    return type == MB_T_HELLO || type == MB_T_PLAN_CHUNK || type == MB_T_NO_CHANGE ||
           type == MB_T_RESUME || type == MB_T_STOP || type == MB_T_ACK ||
           type == MB_T_HEARTBEAT;
}

static uint16_t u16_at(const uint8_t *p)
{
    return (uint16_t)(p[0] | ((uint16_t)p[1] << 8));
}

uint8_t mb_parse_host(const uint8_t *body, mb_host_frame_t *f)
{
    uint8_t n = body[0];
    const uint8_t *p = body + 3;
    uint8_t i, code;
    f->seq = body[1];
    f->type = body[2];
    f->value = 0;
    f->status = 0;
    f->plan_id = f->total = f->offset = 0;
    f->codes = 0;
    switch (f->type) {
    case MB_T_HELLO:
        f->value = p[0];
        return n == 1;
    case MB_T_PLAN_CHUNK:
        if (n < 8) {
            return 0;
        }
        f->plan_id = u16_at(p);
        f->total = u16_at(p + 2);
        f->offset = u16_at(p + 4);
        f->value = p[6];
        if (f->value < 1 || f->value > MB_CHUNK_ACTIONS || n != 7 + (f->value + 1) / 2) {
            return 0;
        }
        if ((uint32_t)f->offset + f->value > f->total) {
            return 0;
        }
        for (i = 0; i < f->value; i++) {
            code = (uint8_t)((p[7 + i / 2] >> (4 * (i % 2))) & 15u);
            if (code > MB_STOP) {
                return 0;
            }
        }
        if ((f->value & 1u) && (p[7 + f->value / 2] >> 4)) {
            return 0; /* the spare nibble must be zero */
        }
        f->codes = p + 7;
        return 1;
    case MB_T_NO_CHANGE:
        f->plan_id = u16_at(p);
        return n == 2;
    case MB_T_RESUME:
    case MB_T_STOP:
    case MB_T_HEARTBEAT:
        return n == 0;
    case MB_T_ACK:
        f->value = p[0];
        f->status = p[1];
        return n == 2 && p[1] < 3;
    default:
        return 0;
    }
}

size_t mb_encode_frame(uint8_t seq, uint8_t type, const uint8_t *payload, uint8_t length,
                       uint8_t *out, size_t capacity)
{
    uint8_t body[MB_MAX_BODY];
    uint8_t n = (uint8_t)(length + 5), i;
    size_t w = 1, code_at = 0;
    uint8_t code = 1;
    uint16_t crc;
    if (length > MB_MAX_PAYLOAD || capacity < (size_t)n + 2) {
        return 0;
    }
    body[0] = length;
    body[1] = seq;
    body[2] = type;
    for (i = 0; i < length; i++) {
        body[3 + i] = payload[i];
    }
    crc = mb_crc16(body, (uint8_t)(n - 2));
    body[n - 2] = (uint8_t)(crc & 0xFFu);
    body[n - 1] = (uint8_t)(crc >> 8);
    /* COBS: a body is shorter than 254 bytes, so no block is full. */
    for (i = 0; i < n; i++) {
        if (body[i] == 0) {
            out[code_at] = code;
            code_at = w++;
            code = 1;
        } else {
            out[w++] = body[i];
            code++;
        }
    }
    out[code_at] = code;
    out[w++] = 0;
    return w;
}
