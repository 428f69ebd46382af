"""The executive level (section 6.2): the two control strategies and the front-stop check.

Strategy 1, change of orientation: each wheel driven at its Table 2 duty and direction
until it has counted its ne pulses since the reset, then that wheel stops.
Strategy 2, linear displacement: Table 4 on the side sensors picks KD/TL/TR, Table 5 gives
the duties, both wheels forward. With ``hold_at_borders`` the robot keeps direction while
the magnetometer shows a landmark (y below the border threshold): it is passing a border's
posts then, and a near-zero side reading is a post's glint, not a partition close by.
"""

from __future__ import annotations

from mazebot_lab.robot.tables import ControlTables, Decision, SpotTurnSetting
from mazebot_lab.sim.frames import MotorCommand, SensorFrame

_FRONT_LEFT, _FRONT_RIGHT, _SIDE_LEFT, _SIDE_RIGHT = 0, 1, 2, 3  # SensorFrame.td_us
_Y = 1  # SensorFrame.mag_uT


class Executive:
    """Motor commands from the tables; the commands are built once, not per tick."""

    def __init__(self, tables: ControlTables) -> None:
        self._tables = tables
        dir_left, dir_right = tables.forward_dir
        self._linear = {
            decision: MotorCommand(duty[0], duty[1], dir_left, dir_right)
            for decision, duty in tables.duty.items()
        }

    def spot_turn(
        self, action: int, left_pulses: int, right_pulses: int
    ) -> tuple[MotorCommand, bool]:
        """Table 2 for ``action`` given the pulses since the reset; (command, both done)."""
        return spot_turn_command(self._tables.spot_turns[action], left_pulses, right_pulses)

    def turn_pulses(self, action: int) -> tuple[int, int]:
        """Table 2's ne (left, right) for ``action``."""
        pulses = self._tables.spot_turns[action].pulses
        return (pulses[0], pulses[1])

    def linear(self, frame: SensorFrame) -> tuple[MotorCommand, Decision]:
        """Tables 4 and 5 on the side sensors: the command and the decision behind it."""
        tables = self._tables
        if tables.hold_at_borders and frame.mag_uT[_Y] < tables.hold_below_uT:
            return self._linear[Decision.KD], Decision.KD
        decision = tables.lookup(frame.td_us[_SIDE_LEFT], frame.td_us[_SIDE_RIGHT])
        return self._linear[decision], decision

    def steer(self, decision: Decision) -> MotorCommand:
        """Table 5's command for ``decision``, whatever the sensors read."""
        return self._linear[decision]

    def front_blocked(self, frame: SensorFrame) -> bool:
        """Either front sensor below ``front_stop_us`` (too close to an obstacle)."""
        limit = self._tables.front_stop_us
        return frame.td_us[_FRONT_LEFT] < limit or frame.td_us[_FRONT_RIGHT] < limit


def spot_turn_command(
    setting: SpotTurnSetting, left_pulses: int, right_pulses: int
) -> tuple[MotorCommand, bool]:
    """A wheel runs at its duty and direction until it has counted its pulses, then stops."""
    left_done = left_pulses >= setting.pulses[0]
    right_done = right_pulses >= setting.pulses[1]
    command = MotorCommand(
        0 if left_done else setting.duty[0],
        0 if right_done else setting.duty[1],
        setting.dir[0],
        setting.dir[1],
    )
    return command, left_done and right_done
