/* For the host build: the structs' sizes, so the ctypes side can check its layouts
 * (mazebot_lab/firmware/structs.py). The AVR link drops these (--gc-sections). */
#include <stddef.h>

#include <string.h>

#include "mb_codec.h"
#include "mb_link.h"
#include "mb_types.h"

size_t mb_sizeof_params(void) { return sizeof(mb_params_t); }
size_t mb_sizeof_frame(void) { return sizeof(mb_frame_t); }
size_t mb_sizeof_command(void) { return sizeof(mb_command_t); }
size_t mb_sizeof_message(void) { return sizeof(mb_message_t); }
size_t mb_sizeof_event(void) { return sizeof(mb_event_t); }
size_t mb_sizeof_state(void) { return sizeof(mb_state_t); }
size_t mb_sizeof_output(void) { return sizeof(mb_output_t); }
size_t mb_sizeof_decoder(void) { return sizeof(mb_decoder_t); }
size_t mb_sizeof_link(void) { return sizeof(mb_link_t); }
size_t mb_sizeof_link_params(void) { return sizeof(mb_link_params_t); }
size_t mb_sizeof_host_frame(void) { return sizeof(mb_host_frame_t); }

typedef struct {
    uint8_t *buffer;
    size_t capacity;
    size_t n;
} buffer_sink_t;

static void to_buffer(void *ctx, const uint8_t *frame, uint8_t n)
{
    buffer_sink_t *sink = (buffer_sink_t *)ctx;
    if (sink->n + n <= sink->capacity) {
        memcpy(sink->buffer + sink->n, frame, n);
    }
    sink->n += n;
}

/* mb_link_tx into a buffer; the bytes written, or more than ``capacity`` when they did not
 * fit (then the buffer holds the frames that did). */
size_t mb_link_tx_buffer(mb_link_t *l, const mb_output_t *out, const mb_frame_t *f,
                         uint32_t now_ms, uint16_t backlog, uint8_t *buffer, size_t capacity)
{
    buffer_sink_t sink;
    sink.buffer = buffer;
    sink.capacity = capacity;
    sink.n = 0;
    mb_link_tx(l, out, f, now_ms, backlog, to_buffer, &sink);
    return sink.n;
}

/* mb_link_rx for each of ``n`` bytes. */
void mb_link_rx_bytes(mb_link_t *l, const uint8_t *data, size_t n, uint32_t now_ms)
{
    size_t i;
    for (i = 0; i < n; i++) {
        mb_link_rx(l, data[i], now_ms);
    }
}
