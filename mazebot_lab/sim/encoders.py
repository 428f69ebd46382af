"""The single-channel optical wheel encoders, read by polling a pin in the main loop.

The disc on the wheel's inner side alternates dark and light segments; each segment is
one pulse, ``pi * wheel_diameter / counts_per_rev`` of the wheel's rim travel (about 1 cm).
The disc turns with the wheel, so it counts the wheel's rotation, not the body's motion: a
wheel spinning against a wall counts, and a slipping wheel counts more than the ground it
covers. The loop sees only the pin's state when it polls: a change since the last poll
counts one pulse. The loop does not poll while it reads the sensors (``Simulator``, each tick):
an edge in that time counts at the first poll after it, and when the wheel passes more than
one segment between polls, changes cancel out and pulses are missed. There is no direction
channel: the count rises whichever way the wheel turns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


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


def disc_pins(travel_m: npt.NDArray[np.float64], per_m: float) -> npt.NDArray[np.int64]:
    """The pin state at each wheel position (signed rim travel, m, disc phase included)."""
    return np.floor(travel_m * per_m).astype(np.int64) & 1


def poll(state: EncoderState, pins: npt.NDArray[np.int64]) -> EncoderState:
    """Count the pin changes seen over a sequence of polls (pin states in poll order)."""
    if pins.size == 0:
        return state
    changes = int(np.count_nonzero(pins[1:] != pins[:-1])) + (int(pins[0]) != state.pin)
    return EncoderState(int(pins[-1]), state.count + changes)


def poll_times_s(
    t0_s: float, t1_s: float, poll_rate_hz: float, resume_s: float = 0.0
) -> npt.NDArray[np.float64]:
    """The main loop's poll instants in (t0_s, t1_s]: every 1 / poll_rate_hz from ``resume_s``,
    when the loop came back from its last blocking sensor read."""
    first = max(math.floor((t0_s - resume_s) * poll_rate_hz + 1e-9) + 1, 0)
    last = math.floor((t1_s - resume_s) * poll_rate_hz + 1e-9)
    return resume_s + np.arange(first, last + 1, dtype=np.float64) / poll_rate_hz
