/* Bytes on the serial link: one ASCII line per message (mazebot_lab/link/codec.py).
 *
 * Frame: "$<K>[,<field>...]*<HH>\n", HH the XOR of the bytes between '$' and '*' in
 * uppercase hex; a '\r' before the '\n' is accepted. The decoder takes one byte at a time,
 * never reads past its fixed line buffer, drops a bad frame (counted by reason) and
 * resynchronises on the next '$'. */
#ifndef MB_CODEC_H
#define MB_CODEC_H

#include <stddef.h>

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Why a frame was dropped: indices of mb_decoder_t.dropped (codec.py's reasons). */
enum mb_drop {
    MB_DROP_OVERSIZE = 0,
    MB_DROP_TRUNCATED = 1,
    MB_DROP_NO_CHECKSUM = 2,
    MB_DROP_BAD_CHECKSUM = 3,
    MB_DROP_MALFORMED = 4,
    MB_N_DROPS = 5
};

typedef struct {
    uint8_t line[MB_MAX_FRAME_BYTES]; /* from '$' on; a plan's codes are decoded in place */
    uint16_t length;
    uint8_t in_frame;
    uint16_t dropped[MB_N_DROPS]; /* saturating counts */
    uint32_t skipped_bytes;       /* bytes outside any frame */
} mb_decoder_t;

void mb_decoder_init(mb_decoder_t *d);
/* Feed one byte; 1 when it completed a message, written to ``*m`` (a plan's ``actions``
 * point into the decoder's line: use them before the next byte). */
uint8_t mb_decoder_feed(mb_decoder_t *d, uint8_t byte, mb_message_t *m);
/* The frame of ``m`` into ``out``; its length, or 0 when it does not fit ``capacity`` or
 * ``m`` is not a valid message. */
size_t mb_encode(const mb_message_t *m, uint8_t *out, size_t capacity);

#ifdef __cplusplus
}
#endif

#endif
