"""The hash of the generated tables that the handshake compares: FNV-1a (32 bits) of the
controller's parameters laid out as ``mb_params_t`` without padding, each field in order,
arrays flattened, each value little-endian in its C width. The firmware computes it from its
``mb_robot_params`` (``mb_params_hash``), the host from its composed config, the same way.
"""

from __future__ import annotations

import struct
from typing import Any

from mazebot_lab.firmware.structs import to_struct
from mazebot_lab.robot.params import ControllerParams

FNV_OFFSET = 0x811C9DC5
FNV_PRIME = 0x01000193

# mb_params_t's fields in order, with the struct format of one element.
FIELDS = (
    ("turn_duty", "B"),
    ("turn_dir", "B"),
    ("turn_pulses", "H"),
    ("n_left_bins", "B"),
    ("n_right_bins", "B"),
    ("left_bin_high_us", "H"),
    ("right_bin_high_us", "H"),
    ("decision", "B"),
    ("linear_duty", "B"),
    ("forward_dir", "B"),
    ("front_stop_us", "H"),
    ("entrance_pulses", "H"),
    ("plan_request_pulses", "H"),
    ("y_below_uT", "h"),
    ("post_left_us", "H"),
    ("post_right_us", "H"),
    ("strategy", "B"),
    ("within_dip", "B"),
    ("at_midpoint", "B"),
    ("z_above_uT", "h"),
    ("min_pulses_between_borders", "H"),
    ("turn_settle_ticks", "H"),
    ("turn_settle_quiet_ticks", "H"),
    ("hold_at_borders", "B"),
    ("hold_below_uT", "h"),
    ("correction_q8", "H"),
    ("max_correction_ticks", "H"),
)


def fnv1a(data: bytes) -> int:
    h = FNV_OFFSET
    for byte in data:
        h = ((h ^ byte) * FNV_PRIME) & 0xFFFFFFFF
    return h


def _flat(value: Any) -> list[int]:
    if isinstance(value, int):
        return [value]
    return [v for item in value for v in _flat(item)]


def params_bytes(params: ControllerParams) -> bytes:
    """The canonical bytes of ``params`` (Table 4 padded to MAX_BINS x MAX_BINS with zeros)."""
    c = to_struct(params)
    out = bytearray()
    for name, fmt in FIELDS:
        values = _flat(getattr(c, name))
        out += struct.pack(f"<{len(values)}{fmt}", *values)
    return bytes(out)


def tables_hash(params: ControllerParams) -> int:
    """The hash the robot's hello_reply carries for these parameters."""
    return fnv1a(params_bytes(params))
