"""robot/frames.py: a SensorFrame in the core's integers, and a command's limits and cuts."""

from __future__ import annotations

import dataclasses
import math

from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.robot.frames import (
    INT16_MAX,
    NO_LIMIT,
    UINT16_MAX,
    ControlFrame,
    MotorCommand,
    SensorFrame,
    _uint16,
    whole_uT,
)

# every reading a model could give, the edges of int16 and uint16 and beyond
_TD = st.integers(-5, UINT16_MAX + 5) | st.integers(-(2**40), 2**40)
_FLUX = (
    st.floats(allow_nan=True, allow_infinity=True)
    | st.floats(-INT16_MAX - 2.0, INT16_MAX + 2.0)
    | st.sampled_from([INT16_MAX - 0.5, INT16_MAX + 0.5, -INT16_MAX - 0.5, -INT16_MAX + 0.5])
)


@given(td=st.tuples(_TD, _TD, _TD, _TD), mag=st.tuples(_FLUX, _FLUX, _FLUX))
def test_a_control_frame_is_each_reading_converted_alone(
    td: tuple[int, int, int, int], mag: tuple[float, float, float]
) -> None:
    """``ControlFrame.of`` (its in-range shortcuts) gives what ``_uint16`` and ``whole_uT``
    give each value, NaN and the infinities included."""
    frame = SensorFrame(0.05, td, mag, 3, 4)
    got = ControlFrame.of(frame)
    assert got.td_us == tuple(_uint16(v) for v in td)
    assert got.mag_uT == tuple(whole_uT(v) for v in mag)
    assert all(type(v) is int for v in (*got.td_us, *got.mag_uT))
    assert (got.enc_left, got.enc_right) == (3, 4)
    assert ControlFrame.of(frame) is got  # the tick's second ask


def test_whole_uT_rounds_half_up_and_clips() -> None:
    assert [whole_uT(v) for v in (0.5, -0.5, 1.49, -1.5)] == [1, 0, 1, -1]
    assert whole_uT(math.nan) == 0
    assert whole_uT(math.inf) == INT16_MAX and whole_uT(-math.inf) == -INT16_MAX
    assert whole_uT(1e9) == INT16_MAX and whole_uT(-1e9) == -INT16_MAX


_LIMIT = st.integers(NO_LIMIT, 10_000)


@given(
    duties=st.tuples(st.integers(0, 255), st.integers(0, 255)),
    dirs=st.tuples(st.integers(0, 1), st.integers(0, 1)),
    limits=st.tuples(_LIMIT, _LIMIT, _LIMIT),
    new=st.tuples(_LIMIT, _LIMIT, _LIMIT),
    counts=st.tuples(st.integers(0, 10_000), st.integers(0, 10_000)),
)
def test_limits_and_cuts_are_the_replaced_commands(
    duties: tuple[int, int],
    dirs: tuple[int, int],
    limits: tuple[int, int, int],
    new: tuple[int, int, int],
    counts: tuple[int, int],
) -> None:
    """``limited`` and ``cut`` make what ``dataclasses.replace`` makes of the command."""
    cmd = MotorCommand(*duties, *dirs, *limits)
    assert cmd.limited(*new) == dataclasses.replace(
        cmd, stop_left_at=new[0], stop_right_at=new[1], stop_sum_at=new[2]
    )
    left, right = counts
    cut_sum = NO_LIMIT < cmd.stop_sum_at <= left + right
    cut_left = cut_sum or NO_LIMIT < cmd.stop_left_at <= left
    cut_right = cut_sum or NO_LIMIT < cmd.stop_right_at <= right
    expected = dataclasses.replace(
        cmd,
        duty_left=0 if cut_left else cmd.duty_left,
        duty_right=0 if cut_right else cmd.duty_right,
    )
    assert cmd.cut(left, right) == expected
