"""What crosses the boundary between the onboard controller and the robot's hardware.

A ``SensorFrame`` is what the robot senses at one control tick (20 Hz); a ``MotorCommand``
is what the controller drives the L293D inputs with until the next tick. Pure data, the
paper's units: td in us (QTR RC, 4 us timer resolution), flux in uT, encoder pulses.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class MotorCommand:
    """Duty and direction per side, as the controller writes them to the driver pins."""

    duty_left: int  # 0..255, PWM on pin 9
    duty_right: int  # 0..255, PWM on pin 10
    dir_left: int  # rd: 1 forward ("clockwise"), 0 backward; pin 12
    dir_right: int  # pin 13


STOP = MotorCommand(0, 0, 1, 1)


@dataclass(frozen=True, slots=True)
class SensorFrame:
    """One control tick's readings."""

    t_s: float
    td_us: tuple[int, int, int, int]  # front_left, front_right, side_left, side_right
    mag_uT: tuple[float, float, float]  # magnetometer x, y, z in its own axes
    enc_left: int  # pulses counted since power-on, single channel (no direction)
    enc_right: int
    td_off_us: tuple[int, int, int, int] | None = None  # emitters-off reading (on_and_off)
