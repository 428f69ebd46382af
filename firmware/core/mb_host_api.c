/* For the host build: the structs' sizes, so the ctypes side can check its layouts
 * (mazebot_lab/firmware/structs.py). The AVR link drops these (--gc-sections). */
#include <stddef.h>

#include "mb_codec.h"
#include "mb_types.h"

size_t mb_sizeof_params(void) { return sizeof(mb_params_t); }
size_t mb_sizeof_frame(void) { return sizeof(mb_frame_t); }
size_t mb_sizeof_command(void) { return sizeof(mb_command_t); }
size_t mb_sizeof_message(void) { return sizeof(mb_message_t); }
size_t mb_sizeof_event(void) { return sizeof(mb_event_t); }
size_t mb_sizeof_state(void) { return sizeof(mb_state_t); }
size_t mb_sizeof_output(void) { return sizeof(mb_output_t); }
size_t mb_sizeof_decoder(void) { return sizeof(mb_decoder_t); }
