"""Single-channel wheel encoders counted by polling in the main loop (paper section 3.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.sim.encoders import (
    EncoderState,
    disc_pins,
    poll,
    poll_times_s,
    pulse_m,
)

PULSE_M = pulse_m(0.061, 19)


def count(travel_m: np.ndarray) -> int:
    pins = disc_pins(travel_m, 1.0 / PULSE_M)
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
    assert count(travel) == math.floor(travel[-1] / PULSE_M)
    assert count(travel) in (14, 15)


def test_the_count_rises_whichever_way_the_wheel_turns() -> None:
    forward = wheel_at(0.1, 1.0, 1000.0)
    backward = 2 * forward[0] - forward
    assert count(backward) == count(forward) > 0


def test_a_slow_poll_misses_pulses() -> None:
    # At 0.4 m/s a 25 Hz loop sees 1.6 cm, more than one segment, between polls.
    fast = count(wheel_at(0.4, 1.0, 1000.0))
    slow = count(wheel_at(0.4, 1.0, 25.0))
    assert fast == math.floor((0.003 + 0.4) / PULSE_M)
    assert slow < 0.8 * fast


def test_polls_sit_on_one_grid_across_control_periods() -> None:
    first = poll_times_s(0.0, 0.05, 1000.0)
    second = poll_times_s(0.05, 0.10, 1000.0)
    assert len(first) == len(second) == 50
    assert first[-1] == pytest.approx(0.05)
    assert second[0] == pytest.approx(0.051)


def test_polls_resume_when_the_sensor_reads_end() -> None:
    # A tick's reads at t = 0.05 s block the loop for 2.8 ms: the next polls are at
    # 52.8 ms, 53.8 ms, ..., none in between.
    polls = poll_times_s(0.05, 0.06, 1000.0, resume_s=0.0528)
    assert polls[0] == pytest.approx(0.0528)
    assert np.diff(polls) == pytest.approx(np.full(len(polls) - 1, 0.001))
    assert polls[-1] <= 0.06


def test_an_edge_during_a_read_counts_when_the_loop_polls_again() -> None:
    # The wheel crosses a segment edge at 10 ms, inside a read from 9 to 12 ms.
    speed_mps = 0.1
    edge_s = 0.010
    start_m = PULSE_M - speed_mps * edge_s
    polls = np.concatenate(
        [poll_times_s(0.0, 0.009, 1000.0), poll_times_s(0.009, 0.02, 1000.0, 0.012)]
    )
    pins = disc_pins(start_m + speed_mps * polls, 1.0 / PULSE_M)
    counted_at = polls[np.argmax(pins != pins[0])]
    assert counted_at == pytest.approx(0.012)


@given(
    start_m=st.floats(-1.0, 1.0),
    steps_m=st.lists(st.floats(-0.0099, 0.0099), min_size=1, max_size=200),
)
def test_polled_fast_enough_the_count_is_every_segment_edge_passed(
    start_m: float, steps_m: list[float]
) -> None:
    # Under one segment between polls, each pin change is one edge, either way.
    travel = start_m + np.concatenate([[0.0], np.cumsum(steps_m)])
    per_m = 1.0 / PULSE_M
    edges = np.abs(np.diff(np.floor(travel * per_m))).sum()
    assert count(travel) == edges
