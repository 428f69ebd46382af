"""What crosses the boundary between the onboard controller and the robot's hardware.

A ``SensorFrame`` is what the robot senses at one control tick (20 Hz); a ``MotorCommand``
is what the controller drives the L293D inputs with until the next tick; a ``ControlFrame``
is the frame in integers, as the control core (Python or C) reads it. Pure data, the
paper's units: td in us (QTR RC, 4 us timer resolution), flux in uT, encoder pulses.

The encoders are counted by polling in the main loop (section 3.3), which runs far faster
than the 20 Hz sensor reading. So a command may carry pulse limits: the main loop cuts a
wheel's PWM to 0 the moment a count reaches its limit, between two control ticks, as a
spot turn "counts pulses to ne" (Table 2). A limit is an encoder total (pulses since power
on, as in ``SensorFrame``); ``NO_LIMIT`` means none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mazebot_lab.frozen import maker

NO_LIMIT = -1  # a pulse limit that is not set


@dataclass(frozen=True, slots=True)
class MotorCommand:
    """Duty and direction per side, as the controller writes them to the driver pins."""

    duty_left: int  # 0..255, PWM on pin 9
    duty_right: int  # 0..255, PWM on pin 10
    dir_left: int  # rd: 1 forward ("clockwise"), 0 backward; pin 12
    dir_right: int  # pin 13
    stop_left_at: int = NO_LIMIT  # cut the left PWM once the left total reaches this
    stop_right_at: int = NO_LIMIT  # cut the right PWM once the right total reaches this
    stop_sum_at: int = NO_LIMIT  # cut both once left + right totals reach this

    @property
    def has_limits(self) -> bool:
        return max(self.stop_left_at, self.stop_right_at, self.stop_sum_at) > NO_LIMIT

    def cut(self, enc_left: int, enc_right: int) -> MotorCommand:
        """The command the main loop applies at these encoder totals: limits reached cut
        their wheels' duty to 0 (the limits stay, so a cut wheel stays cut)."""
        cut_sum = NO_LIMIT < self.stop_sum_at <= enc_left + enc_right
        cut_left = cut_sum or NO_LIMIT < self.stop_left_at <= enc_left
        cut_right = cut_sum or NO_LIMIT < self.stop_right_at <= enc_right
        if not (cut_left or cut_right):
            return self
        return _new_command(
            0 if cut_left else self.duty_left,
            0 if cut_right else self.duty_right,
            self.dir_left,
            self.dir_right,
            self.stop_left_at,
            self.stop_right_at,
            self.stop_sum_at,
        )

    def limited(self, stop_left_at: int, stop_right_at: int, stop_sum_at: int) -> MotorCommand:
        """The same duties and directions with these pulse limits (``dataclasses.replace``
        of the three, without its field-by-field lookups: a tick makes one)."""
        return _new_command(
            self.duty_left,
            self.duty_right,
            self.dir_left,
            self.dir_right,
            stop_left_at,
            stop_right_at,
            stop_sum_at,
        )


# MotorCommand(*fields), every field in order, without its generated __init__ (frozen.py)
_new_command = maker(MotorCommand)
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


INT16_MAX = 32767
UINT16_MAX = 65535


def whole_uT(flux_uT: float) -> int:
    """A flux to the nearest whole uT, within int16 (the core's unit; the HMC5883L's
    resolution at its 8.1 Ga range is 0.44 uT, so a whole uT loses nothing it resolves).
    A NaN (no reading) is 0."""
    if math.isnan(flux_uT):
        return 0
    if math.isinf(flux_uT):
        return INT16_MAX if flux_uT > 0 else -INT16_MAX
    return max(-INT16_MAX, min(INT16_MAX, math.floor(flux_uT + 0.5)))


def _uint16(td_us: int) -> int:
    return max(0, min(UINT16_MAX, td_us))


@dataclass(frozen=True, slots=True)
class ControlFrame:
    """A ``SensorFrame`` as the control core reads it, integers only (``mb_frame_t``)."""

    td_us: tuple[int, int, int, int]  # front_left, front_right, side_left, side_right
    mag_uT: tuple[int, int, int]  # whole uT
    enc_left: int  # encoder totals
    enc_right: int

    @classmethod
    def of(cls, frame: SensorFrame) -> ControlFrame:
        """The frame in the core's types: td as a uint16, flux in whole uT. A tick asks
        twice (the controller, the telemetry) of one frame: the last answer is kept (both
        are immutable, and the kept frame cannot be freed, so ``is`` tells it)."""
        last_frame, last = _LAST_OF[0]  # one tuple, read at once: safe between threads
        if frame is last_frame and last is not None:
            return last
        td, mag = frame.td_us, frame.mag_uT
        a, b, c, d = td
        if not (0 <= a <= UINT16_MAX and 0 <= b <= UINT16_MAX and 0 <= c <= UINT16_MAX):
            td = (_uint16(a), _uint16(b), _uint16(c), _uint16(d))
        elif not 0 <= d <= UINT16_MAX:
            td = (a, b, c, _uint16(d))
        x, y, z = mag
        # within int16 (NaN is not), a flux's whole uT is its floor(x + 0.5) as whole_uT has it
        if -INT16_MAX <= x <= INT16_MAX and -INT16_MAX <= y <= INT16_MAX:
            if -INT16_MAX <= z <= INT16_MAX:
                mag = (math.floor(x + 0.5), math.floor(y + 0.5), math.floor(z + 0.5))
            else:
                mag = (math.floor(x + 0.5), math.floor(y + 0.5), whole_uT(z))
        else:
            mag = (whole_uT(x), whole_uT(y), whole_uT(z))
        converted = _new_control_frame(td, mag, frame.enc_left, frame.enc_right)
        _LAST_OF[0] = (frame, converted)
        return converted


# ControlFrame(*fields), every field in order, without its generated __init__ (frozen.py)
_new_control_frame = maker(ControlFrame)
# ControlFrame.of's last frame and its conversion
_LAST_OF: list[tuple[SensorFrame | None, ControlFrame | None]] = [(None, None)]
