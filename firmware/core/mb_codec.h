/* Bytes on the serial link (docs/link_protocol.md; mazebot_lab/link/codec.py).
 *
 * A frame on the wire is COBS(body) 0x00, the body LEN SEQ TYPE PAYLOAD[LEN] CRC16 (little-
 * endian CRC-16/CCITT-FALSE of LEN..PAYLOAD). The decoder takes one byte at a time, un-stuffs
 * it into a fixed MB_MAX_BODY buffer, drops a bad frame (counted by reason) and is back in
 * step at the next 0x00. */
#ifndef MB_CODEC_H
#define MB_CODEC_H

#include <stddef.h>

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MB_MAX_PAYLOAD 40
#define MB_MAX_BODY (MB_MAX_PAYLOAD + 5)
#define MB_MAX_ENCODED (MB_MAX_BODY + 1)
#define MB_MAX_WIRE (MB_MAX_ENCODED + 1)
#define MB_CHUNK_ACTIONS 32

/* The TYPE byte. */
enum mb_type {
    MB_T_HELLO = 0x01,
    MB_T_PLAN_CHUNK = 0x02,
    MB_T_NO_CHANGE = 0x03,
    MB_T_RESUME = 0x04,
    MB_T_STOP = 0x05,
    MB_T_ACK = 0x10,
    MB_T_HEARTBEAT = 0x11,
    MB_T_HELLO_REPLY = 0x81,
    MB_T_PLAN_REQUEST = 0x82,
    MB_T_PLAN_FINISHED = 0x83,
    MB_T_STOPPED = 0x84,
    MB_T_TELEMETRY = 0x85,
    MB_T_EVENT = 0x86
};

/* Why a frame was dropped: indices of mb_decoder_t.dropped (codec.py's FRAMING_DROPS). */
enum mb_drop {
    MB_DROP_OVERSIZE = 0,
    MB_DROP_COBS = 1,
    MB_DROP_SHORT = 2,
    MB_DROP_LENGTH = 3,
    MB_DROP_CRC = 4,
    MB_N_DROPS = 5
};

typedef struct {
    uint8_t body[MB_MAX_BODY]; /* the un-stuffed body of the frame in progress */
    uint8_t length;            /* bytes in body */
    uint8_t encoded;           /* stuffed bytes of the frame so far */
    uint8_t remaining;         /* data bytes left in the current COBS block */
    uint8_t code;              /* the current block's code byte */
    uint8_t discarding;        /* an oversize frame: skip to its 0x00 */
    uint16_t dropped[MB_N_DROPS]; /* saturating counts */
    uint16_t frames;           /* frames that passed the checks (wraps) */
} mb_decoder_t;

/* A host-to-robot frame's fields (mb_parse_host). */
typedef struct {
    uint8_t type;
    uint8_t seq;
    uint8_t value;  /* HELLO: protocol; ACK: the acknowledged seq; PLAN_CHUNK: code count */
    uint8_t status; /* ACK: status */
    uint16_t plan_id;
    uint16_t total;
    uint16_t offset;
    const uint8_t *codes; /* PLAN_CHUNK: packed two to a byte, in the decoder's body */
} mb_host_frame_t;

uint16_t mb_crc16(const uint8_t *data, uint8_t n);
void mb_decoder_init(mb_decoder_t *d);
/* Feed one byte; 1 when it completed a frame that passed the framing checks: then d->body
 * holds LEN SEQ TYPE PAYLOAD CRC until the next byte. */
uint8_t mb_decoder_feed(mb_decoder_t *d, uint8_t byte);
/* 1 for a host-to-robot type (or ACK/HEARTBEAT) in ``body``, 0 for a robot-to-host one. */
uint8_t mb_is_host_type(uint8_t type);
/* The host frame in a valid ``body``; 0 when its payload makes no message (malformed). */
uint8_t mb_parse_host(const uint8_t *body, mb_host_frame_t *f);
/* The frame of (seq, type, payload) into ``out``; its length, or 0 when it does not fit
 * ``capacity`` or the payload is longer than MB_MAX_PAYLOAD. */
size_t mb_encode_frame(uint8_t seq, uint8_t type, const uint8_t *payload, uint8_t length,
                       uint8_t *out, size_t capacity);

#ifdef __cplusplus
}
#endif

#endif
