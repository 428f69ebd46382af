"""Single-channel wheel encoders counted by polling in the main loop (paper section 3.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.config.schema import EncoderConfig
from mazebot_lab.sim.encoders import (
    EncoderState,
    disc_pins,
    poll,
    poll_times_s,
    pulse_m,
    segments_per_m,
)

PULSE_M = pulse_m(0.061, 19)


def count(travel_m: np.ndarray, cfg: EncoderConfig) -> int:
    pins = disc_pins(travel_m, segments_per_m(PULSE_M, cfg))
    return poll(EncoderState(int(pins[0])), pins[1:]).count


def wheel_at(speed_mps: float, seconds: float, poll_rate_hz: float) -> np.ndarray:
    """The wheel's travel at each poll of a loop polling at poll_rate_hz."""
    t_s = np.concatenate([[0.0], poll_times_s(0.0, seconds, poll_rate_hz)])
    return 0.003 + speed_mps * t_s  # a disc phase off any segment edge


def test_a_pulse_is_about_1_cm_of_travel() -> None:
    assert pulse_m(0.061, 19) == pytest.approx(math.pi * 0.061 / 19)
    assert 0.0095 < PULSE_M < 0.0105


def test_15_cm_of_travel_polled_fast_is_15_pulses() -> None:
    travel = wheel_at(0.15, 1.0, 1000.0)
    assert count(travel, EncoderConfig()) == math.floor(travel[-1] / PULSE_M)
    assert count(travel, EncoderConfig()) in (14, 15)


def test_the_count_rises_whichever_way_the_wheel_turns() -> None:
    forward = wheel_at(0.1, 1.0, 1000.0)
    backward = 2 * forward[0] - forward
    assert count(backward, EncoderConfig()) == count(forward, EncoderConfig()) > 0


def test_a_slow_poll_misses_pulses() -> None:
    # At 0.4 m/s a 25 Hz loop sees 1.6 cm, more than one segment, between polls.
    fast = count(wheel_at(0.4, 1.0, 1000.0), EncoderConfig(poll_rate_hz=1000.0))
    slow = count(wheel_at(0.4, 1.0, 25.0), EncoderConfig(poll_rate_hz=25.0))
    assert fast == math.floor((0.003 + 0.4) / PULSE_M)
    assert slow < 0.8 * fast


def test_slip_lowers_the_count() -> None:
    travel = wheel_at(0.1, 2.0, 1000.0)
    assert count(travel, EncoderConfig(slip=0.2)) < count(travel, EncoderConfig(slip=0.0))
    assert count(travel, EncoderConfig(slip=0.2)) == pytest.approx(
        0.8 * count(travel, EncoderConfig()), abs=1
    )


def test_polls_sit_on_one_grid_across_control_periods() -> None:
    first = poll_times_s(0.0, 0.05, 1000.0)
    second = poll_times_s(0.05, 0.10, 1000.0)
    assert len(first) == len(second) == 50
    assert first[-1] == pytest.approx(0.05)
    assert second[0] == pytest.approx(0.051)


def test_slip_outside_0_to_1_is_refused_by_value() -> None:
    with pytest.raises(ValueError, match=r"slip 1\.5"):
        segments_per_m(PULSE_M, EncoderConfig(slip=1.5))


@given(
    start_m=st.floats(-1.0, 1.0),
    steps_m=st.lists(st.floats(-0.0099, 0.0099), min_size=1, max_size=200),
)
def test_polled_fast_enough_the_count_is_every_segment_edge_passed(
    start_m: float, steps_m: list[float]
) -> None:
    # Under one segment between polls, each pin change is one edge, either way.
    travel = start_m + np.concatenate([[0.0], np.cumsum(steps_m)])
    per_m = segments_per_m(PULSE_M, EncoderConfig())
    edges = np.abs(np.diff(np.floor(travel * per_m))).sum()
    assert count(travel, EncoderConfig()) == edges
