"""The single-channel optical wheel encoders, read by polling a pin in the main loop.

The disc under the reflective sensor alternates dark and light segments; each segment is
one pulse, ``pi * wheel_diameter / counts_per_rev`` of wheel travel (about 1 cm). The loop
sees only the pin's state when it polls: a change since the last poll counts one pulse.
When the wheel moves more than one segment between polls, changes cancel out and pulses
are missed. There is no direction channel: the count rises whichever way the wheel turns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import EncoderConfig


@dataclass(frozen=True, slots=True)
class EncoderState:
    """The pin's state at the last poll and the pulses counted since power-on."""

    pin: int
    count: int = 0


def pulse_m(wheel_diameter_m: float, counts_per_rev: int) -> float:
    """Wheel travel per pulse, m."""
    if counts_per_rev < 1:
        raise ValueError(f"encoder_counts_per_rev {counts_per_rev} must be at least 1")
    return math.pi * wheel_diameter_m / counts_per_rev


def segments_per_m(pulse_len_m: float, cfg: EncoderConfig) -> float:
    """Disc segments that pass the sensor per metre of ground travel.

    Wheel slip loses the fraction ``cfg.slip`` of the travel before it reaches the disc.
    """
    if not 0.0 <= cfg.slip < 1.0:
        raise ValueError(f"encoder slip {cfg.slip} must be in [0, 1)")
    return (1.0 - cfg.slip) / pulse_len_m


def disc_pins(travel_m: npt.NDArray[np.float64], per_m: float) -> npt.NDArray[np.int64]:
    """The pin state at each wheel position (signed ground travel, m, disc phase included)."""
    return np.floor(travel_m * per_m).astype(np.int64) & 1


def poll(state: EncoderState, pins: npt.NDArray[np.int64]) -> EncoderState:
    """Count the pin changes seen over a sequence of polls (pin states in poll order)."""
    if pins.size == 0:
        return state
    changes = int(np.count_nonzero(pins[1:] != pins[:-1])) + (int(pins[0]) != state.pin)
    return EncoderState(int(pins[-1]), state.count + changes)


def poll_times_s(t0_s: float, t1_s: float, poll_rate_hz: float) -> npt.NDArray[np.float64]:
    """The main loop's poll instants in (t0_s, t1_s], on a fixed 1 / poll_rate_hz grid."""
    first = math.floor(t0_s * poll_rate_hz + 1e-9) + 1
    last = math.floor(t1_s * poll_rate_hz + 1e-9)
    return np.arange(first, last + 1, dtype=np.float64) / poll_rate_hz
