"""The control core's structs in ctypes (``firmware/core/mb_types.h``) and its functions.

The layouts are checked against the library's own ``sizeof`` at load, so a struct changed
on one side only fails there with a clear message, not with garbage decisions.
"""

from __future__ import annotations

import ctypes
from ctypes import (
    POINTER,
    Structure,
    c_int16,
    c_int32,
    c_size_t,
    c_uint8,
    c_uint16,
    c_uint32,
)
from pathlib import Path
from typing import Any

from mazebot_lab.robot.params import MAX_BINS, N_ACTIONS, N_DECISIONS, ControllerParams

PLAN_CAPACITY = 286
MAX_EVENTS = 8
MAX_OUTBOX = 4
EVENT_ARGS = 5
N_DROPS = 5
MAX_BODY = 45
LINK_MAX_ACKS = 4
LINK_MAX_RELIABLE = 4
LINK_MAX_EVENTS = 3
LINK_EVENT_ARGS = 3
N_LINK_COUNTS = 15

Pair8 = c_uint8 * 2
Pair16 = c_uint16 * 2


class MbParams(Structure):
    _fields_ = [
        ("turn_duty", Pair8 * N_ACTIONS),
        ("turn_dir", Pair8 * N_ACTIONS),
        ("turn_pulses", Pair16 * N_ACTIONS),
        ("n_left_bins", c_uint8),
        ("n_right_bins", c_uint8),
        ("left_bin_high_us", c_uint16 * MAX_BINS),
        ("right_bin_high_us", c_uint16 * MAX_BINS),
        ("decision", (c_uint8 * MAX_BINS) * MAX_BINS),
        ("linear_duty", Pair8 * N_DECISIONS),
        ("forward_dir", Pair8),
        ("front_stop_us", c_uint16),
        ("entrance_pulses", c_uint16),
        ("plan_request_pulses", c_uint16),
        ("y_below_uT", c_int16),
        ("post_left_us", Pair16),
        ("post_right_us", Pair16),
        ("strategy", c_uint8),
        ("within_dip", c_uint8),
        ("at_midpoint", c_uint8),
        ("z_above_uT", c_int16),
        ("min_pulses_between_borders", c_uint16),
        ("turn_settle_ticks", c_uint16),
        ("turn_settle_quiet_ticks", c_uint16),
        ("hold_at_borders", c_uint8),
        ("hold_below_uT", c_int16),
        ("correction_q8", c_uint16),
        ("max_correction_ticks", c_uint16),
    ]


# The fields of the structs a tick reads and writes, once: the host library's layout below,
# and the AVR's (packed, 16-bit pointers) in backends/simavr.py, which reads them from the
# emulated chip's memory.
FRAME_FIELDS: list[tuple[str, Any]] = [
    ("td_us", c_uint16 * 4),
    ("mag_uT", c_int16 * 3),
    ("enc_left", c_int32),
    ("enc_right", c_int32),
]
COMMAND_FIELDS: list[tuple[str, Any]] = [
    ("duty_left", c_uint8),
    ("duty_right", c_uint8),
    ("dir_left", c_uint8),
    ("dir_right", c_uint8),
    ("stop_left_at", c_int32),
    ("stop_right_at", c_int32),
    ("stop_sum_at", c_int32),
]
EVENT_FIELDS: list[tuple[str, Any]] = [("code", c_uint8), ("args", c_int32 * EVENT_ARGS)]


def message_fields(actions_pointer: Any) -> list[tuple[str, Any]]:
    """``mb_message_t``'s fields, ``actions`` a pointer of the target's width."""
    return [
        ("kind", c_uint8),
        ("reason", c_uint8),
        ("plan_id", c_uint16),
        ("action_index", c_uint16),
        ("n_actions", c_uint16),
        ("actions", actions_pointer),
        ("packed", c_uint8),
    ]


def output_fields(command: Any, event: Any, message: Any) -> list[tuple[str, Any]]:
    """``mb_output_t``'s fields, with the target's command, event and message structs."""
    return [
        ("command", command),
        ("operation", c_uint8),
        ("decision", c_uint8),
        ("action_code", c_int16),
        ("action_index", c_int32),
        ("enc_left_since_reset", c_int32),
        ("enc_right_since_reset", c_int32),
        ("n_events", c_uint8),
        ("n_outbox", c_uint8),
        ("events", event * MAX_EVENTS),
        ("outbox", message * MAX_OUTBOX),
    ]


class MbFrame(Structure):
    _fields_ = FRAME_FIELDS


class MbCommand(Structure):
    _fields_ = COMMAND_FIELDS


class MbMessage(Structure):
    _fields_ = message_fields(POINTER(c_uint8))


class MbEvent(Structure):
    _fields_ = EVENT_FIELDS


class MbState(Structure):
    _fields_ = [
        ("operation", c_uint8),
        ("resume_operation", c_uint8),
        ("turn_action", c_uint8),
        ("turn_started", c_uint8),
        ("plan_requested", c_uint8),
        ("posts_seen", c_uint8),
        ("plan_id", c_uint16),
        ("plan_length", c_uint16),
        ("settle_ticks", c_uint16),
        ("quiet_ticks", c_uint16),
        ("action_index", c_int32),
        ("turn_seen_left", c_int32),
        ("turn_seen_right", c_int32),
        ("reset_left", c_int32),
        ("reset_right", c_int32),
        ("exit_start_sum", c_int32),
        ("first_post_left", c_int32),
        ("first_post_right", c_int32),
        ("left_post_sum", c_int32),
        ("right_post_sum", c_int32),
        ("correction_ticks", c_int16),
        ("plan", c_uint8 * PLAN_CAPACITY),
    ]


class MbOutput(Structure):
    _fields_ = output_fields(MbCommand, MbEvent, MbMessage)


class MbDecoder(Structure):
    _fields_ = [
        ("body", c_uint8 * MAX_BODY),
        ("length", c_uint8),
        ("encoded", c_uint8),
        ("remaining", c_uint8),
        ("code", c_uint8),
        ("discarding", c_uint8),
        ("dropped", c_uint16 * N_DROPS),
        ("frames", c_uint16),
    ]


class MbHostFrame(Structure):
    _fields_ = [
        ("type", c_uint8),
        ("seq", c_uint8),
        ("value", c_uint8),
        ("status", c_uint8),
        ("plan_id", c_uint16),
        ("total", c_uint16),
        ("offset", c_uint16),
        ("codes", POINTER(c_uint8)),
    ]


class MbLinkParams(Structure):
    _fields_ = [
        ("tables_hash", c_uint32),
        ("watchdog_ms", c_uint16),
        ("tx_budget", c_uint16),
        ("heartbeat_ms", c_uint16),
        ("resend_ms", c_uint16),
        ("telemetry_every", c_uint8),
        ("max_resends", c_uint8),
    ]


class MbLinkMsg(Structure):
    _fields_ = [
        ("type", c_uint8),
        ("reason", c_uint8),
        ("plan_id", c_uint16),
        ("action_index", c_uint16),
    ]


class MbLinkEv(Structure):
    _fields_ = [("code", c_uint8), ("n", c_uint8), ("args", c_int32 * LINK_EVENT_ARGS)]


class MbLink(Structure):
    _fields_ = [
        ("decoder", MbDecoder),
        ("params", POINTER(MbLinkParams)),
        ("counts", c_uint16 * N_LINK_COUNTS),
        ("last_rx_ms", c_uint32),
        ("last_tx_ms", c_uint32),
        ("rx_last_seq", c_uint8),
        ("heard", c_uint8),
        ("watchdog", c_uint8),
        ("host_stop", c_uint8),
        ("hello_pending", c_uint8),
        ("n_acks", c_uint8),
        ("ack_seq", c_uint8 * LINK_MAX_ACKS),
        ("ack_status", c_uint8 * LINK_MAX_ACKS),
        ("n_events", c_uint8),
        ("events", MbLinkEv * LINK_MAX_EVENTS),
        ("assembling", c_uint8),
        ("plan_id", c_uint16),
        ("plan_total", c_uint16),
        ("plan_received", c_uint16),
        ("codes", c_uint8 * ((PLAN_CAPACITY + 1) // 2)),
        ("waiting", c_uint8),
        ("waiting_plan_id", c_uint16),
        ("tx_seq", c_uint8),
        ("n_queue", c_uint8),
        ("queue", MbLinkMsg * LINK_MAX_RELIABLE),
        ("in_flight", c_uint8),
        ("flight_seq", c_uint8),
        ("flight_resends", c_uint8),
        ("flight_sent_ms", c_uint32),
        ("flight", MbLinkMsg),
        ("tick", c_uint16),
        ("since_telemetry", c_uint8),
    ]


STRUCTS: dict[str, type[Structure]] = {
    "params": MbParams,
    "frame": MbFrame,
    "command": MbCommand,
    "message": MbMessage,
    "event": MbEvent,
    "state": MbState,
    "output": MbOutput,
    "decoder": MbDecoder,
    "host_frame": MbHostFrame,
    "link_params": MbLinkParams,
    "link": MbLink,
}


class CoreLibrary:
    """The loaded library with its functions typed."""

    def __init__(self, path: Path) -> None:
        lib = ctypes.CDLL(str(path))
        self.path = path
        for name, struct in STRUCTS.items():
            size = getattr(lib, f"mb_sizeof_{name}")
            size.restype, size.argtypes = c_size_t, []
            if size() != ctypes.sizeof(struct):
                raise RuntimeError(
                    f"{path}: mb_{name}_t is {size()} bytes in C and {ctypes.sizeof(struct)} "
                    "in mazebot_lab/firmware/structs.py: the two layouts differ"
                )
        self.init = lib.mb_init
        self.init.argtypes, self.init.restype = [POINTER(MbState)], None
        self.tick_begin = lib.mb_tick_begin
        self.tick_begin.argtypes, self.tick_begin.restype = [POINTER(MbOutput)], None
        self.receive = lib.mb_receive
        self.receive.argtypes = [
            POINTER(MbState),
            POINTER(MbParams),
            POINTER(MbFrame),
            POINTER(MbMessage),
            POINTER(MbOutput),
        ]
        self.receive.restype = None
        self.run = lib.mb_run
        self.run.argtypes = [
            POINTER(MbState),
            POINTER(MbParams),
            POINTER(MbFrame),
            POINTER(MbOutput),
        ]
        self.run.restype = None
        self.decoder_init = lib.mb_decoder_init
        self.decoder_init.argtypes, self.decoder_init.restype = [POINTER(MbDecoder)], None
        self.decoder_feed = lib.mb_decoder_feed
        self.decoder_feed.argtypes = [POINTER(MbDecoder), c_uint8]
        self.decoder_feed.restype = c_uint8
        self.is_host_type = lib.mb_is_host_type
        self.is_host_type.argtypes, self.is_host_type.restype = [c_uint8], c_uint8
        self.parse_host = lib.mb_parse_host
        self.parse_host.argtypes = [POINTER(c_uint8), POINTER(MbHostFrame)]
        self.parse_host.restype = c_uint8
        self.encode_frame = lib.mb_encode_frame
        self.encode_frame.argtypes = [
            c_uint8,
            c_uint8,
            POINTER(c_uint8),
            c_uint8,
            POINTER(c_uint8),
            c_size_t,
        ]
        self.encode_frame.restype = c_size_t
        self.params_hash = lib.mb_params_hash
        self.params_hash.argtypes, self.params_hash.restype = [POINTER(MbParams)], c_uint32
        self.link_init = lib.mb_link_init
        self.link_init.argtypes = [POINTER(MbLink), POINTER(MbLinkParams)]
        self.link_init.restype = None
        self.link_rx_bytes = lib.mb_link_rx_bytes
        self.link_rx_bytes.argtypes = [POINTER(MbLink), POINTER(c_uint8), c_size_t, c_uint32]
        self.link_rx_bytes.restype = None
        self.link_take = lib.mb_link_take
        self.link_take.argtypes = [POINTER(MbLink), POINTER(MbMessage)]
        self.link_take.restype = c_uint8
        self.link_hold = lib.mb_link_hold
        self.link_hold.argtypes, self.link_hold.restype = [POINTER(MbLink), c_uint32], c_uint8
        self.link_tx_buffer = lib.mb_link_tx_buffer
        self.link_tx_buffer.argtypes = [
            POINTER(MbLink),
            POINTER(MbOutput),
            POINTER(MbFrame),
            c_uint32,
            c_uint16,
            POINTER(c_uint8),
            c_size_t,
        ]
        self.link_tx_buffer.restype = c_size_t


def to_struct(params: ControllerParams) -> MbParams:
    """The params as the C struct (Table 4 padded to MAX_BINS x MAX_BINS)."""
    s = MbParams()
    for i in range(N_ACTIONS):
        s.turn_duty[i][:] = params.turn_duty[i]
        s.turn_dir[i][:] = params.turn_dir[i]
        s.turn_pulses[i][:] = params.turn_pulses[i]
    s.n_left_bins = len(params.left_bin_high_us)
    s.n_right_bins = len(params.right_bin_high_us)
    s.left_bin_high_us[: s.n_left_bins] = params.left_bin_high_us
    s.right_bin_high_us[: s.n_right_bins] = params.right_bin_high_us
    for row, codes in enumerate(params.decision):
        s.decision[row][: len(codes)] = codes
    for i in range(N_DECISIONS):
        s.linear_duty[i][:] = params.linear_duty[i]
    s.forward_dir[:] = params.forward_dir
    for name in (
        "front_stop_us",
        "entrance_pulses",
        "plan_request_pulses",
        "y_below_uT",
        "strategy",
        "within_dip",
        "at_midpoint",
        "z_above_uT",
        "min_pulses_between_borders",
        "turn_settle_ticks",
        "turn_settle_quiet_ticks",
        "hold_at_borders",
        "hold_below_uT",
        "correction_q8",
        "max_correction_ticks",
    ):
        setattr(s, name, getattr(params, name))
    s.post_left_us[:] = params.post_left_us
    s.post_right_us[:] = params.post_right_us
    return s
