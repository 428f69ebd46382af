"""The executive level (section 6.2): the two control strategies and the front-stop check.

Strategy 1, change of orientation: each wheel driven at its Table 2 duty and direction
until it has counted its ne pulses since the reset, then that wheel stops.
Strategy 2, linear displacement: Table 4 on the side sensors picks KD/TL/TR, Table 5 gives
the duties, both wheels forward. With ``hold_at_borders`` the robot keeps direction while
the magnetometer shows a landmark (y below ``hold_below_uT``): it is passing a border's
posts then, and a near-zero side reading is a post's glint, not a partition close by.
"""

from __future__ import annotations

from mazebot_lab.robot.actions import DECISIONS, Decision
from mazebot_lab.robot.frames import ControlFrame, MotorCommand
from mazebot_lab.robot.params import ControllerParams

_FRONT_LEFT, _FRONT_RIGHT, _SIDE_LEFT, _SIDE_RIGHT = 0, 1, 2, 3  # ControlFrame.td_us
_Y = 1  # ControlFrame.mag_uT


def bin_index(highs_us: tuple[int, ...], td_us: int) -> int:
    """The Table 4 bin of a reading; past the last bin's end (timeout) it is the last bin."""
    for i, high in enumerate(highs_us):
        if td_us <= high:
            return i
    return len(highs_us) - 1


class Executive:
    """Motor commands from the tables; the commands are built once, not per tick."""

    def __init__(self, params: ControllerParams) -> None:
        self._params = params
        dir_left, dir_right = params.forward_dir
        self._linear = tuple(
            MotorCommand(duty[0], duty[1], dir_left, dir_right) for duty in params.linear_duty
        )

    def spot_turn(
        self, action: int, left_pulses: int, right_pulses: int
    ) -> tuple[MotorCommand, bool]:
        """Table 2 for ``action`` given the pulses since the reset; (command, both done).

        A wheel runs at its duty and direction until it has counted its pulses, then stops.
        """
        p = self._params
        ne_left, ne_right = p.turn_pulses[action]
        left_done = left_pulses >= ne_left
        right_done = right_pulses >= ne_right
        duty_left, duty_right = p.turn_duty[action]
        dir_left, dir_right = p.turn_dir[action]
        command = MotorCommand(
            0 if left_done else duty_left, 0 if right_done else duty_right, dir_left, dir_right
        )
        return command, left_done and right_done

    def turn_pulses(self, action: int) -> tuple[int, int]:
        """Table 2's ne (left, right) for ``action``."""
        return self._params.turn_pulses[action]

    def lookup(self, td_left_us: int, td_right_us: int) -> Decision:
        """Table 4: the control action for the side sensors' readings (us)."""
        p = self._params
        row = bin_index(p.left_bin_high_us, td_left_us)
        return DECISIONS[p.decision[row][bin_index(p.right_bin_high_us, td_right_us)]]

    def linear(self, frame: ControlFrame) -> tuple[MotorCommand, Decision]:
        """Tables 4 and 5 on the side sensors: the command and the decision behind it."""
        p = self._params
        if p.hold_at_borders and frame.mag_uT[_Y] < p.hold_below_uT:
            decision = Decision.KD
        else:
            decision = self.lookup(frame.td_us[_SIDE_LEFT], frame.td_us[_SIDE_RIGHT])
        return self._linear[decision.code], decision

    def steer(self, decision: Decision) -> MotorCommand:
        """Table 5's command for ``decision``, whatever the sensors read."""
        return self._linear[decision.code]

    def front_blocked(self, frame: ControlFrame) -> bool:
        """Either front sensor below ``front_stop_us`` (too close to an obstacle)."""
        limit = self._params.front_stop_us
        return frame.td_us[_FRONT_LEFT] < limit or frame.td_us[_FRONT_RIGHT] < limit
