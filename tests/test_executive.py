"""The executive level (section 6.2): spot turns by Table 2, linear displacement by Tables
4 and 5, and the front stop."""

from __future__ import annotations

import dataclasses

import pytest
from test_tables import paper_run_config, paper_tables

from mazebot_lab.firmware.params import controller_params
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.executive import Executive
from mazebot_lab.robot.frames import ControlFrame, MotorCommand
from mazebot_lab.robot.tables import ControlTables


def built(tables: ControlTables) -> Executive:
    config = paper_run_config()
    return Executive(controller_params(tables, config.localization, config.robot))


def frame(front: tuple[int, int] = (500, 500), side: tuple[int, int] = (60, 60)) -> ControlFrame:
    return ControlFrame(
        td_us=(front[0], front[1], side[0], side[1]),
        mag_uT=(0, 20, -45),
        enc_left=0,
        enc_right=0,
    )


@pytest.fixture(scope="module")
def executive() -> Executive:
    return built(paper_tables())


def test_turn_left_drives_the_left_wheel_back_and_the_right_forward_at_90_until_6_pulses(
    executive: Executive,
) -> None:
    for pulses in range(6):
        assert executive.spot_turn(1, pulses, pulses) == (MotorCommand(90, 90, 0, 1), False)
    assert executive.spot_turn(1, 6, 6) == (MotorCommand(0, 0, 0, 1), True)


def test_turn_right_drives_the_left_wheel_forward_and_the_right_back(
    executive: Executive,
) -> None:
    assert executive.spot_turn(2, 0, 0) == (MotorCommand(90, 90, 1, 0), False)


def test_a_wheel_that_has_counted_its_pulses_stops_while_the_other_goes_on(
    executive: Executive,
) -> None:
    assert executive.spot_turn(1, 6, 5) == (MotorCommand(0, 90, 0, 1), False)
    assert executive.spot_turn(1, 4, 7) == (MotorCommand(90, 0, 0, 1), False)


def test_turn_back_counts_13_pulses_on_each_wheel(executive: Executive) -> None:
    assert executive.spot_turn(3, 12, 12) == (MotorCommand(90, 90, 0, 1), False)
    assert executive.spot_turn(3, 13, 13) == (MotorCommand(0, 0, 0, 1), True)


@pytest.mark.parametrize("action", [0, 4])
def test_keep_direction_and_stop_do_not_turn(executive: Executive, action: int) -> None:
    assert executive.spot_turn(action, 0, 0) == (MotorCommand(0, 0, 1, 1), True)


@pytest.mark.parametrize(
    "side,decision,command",
    [
        ((60, 60), Decision.KD, MotorCommand(90, 90, 1, 1)),
        ((20, 100), Decision.TR, MotorCommand(120, 50, 1, 1)),
        ((100, 20), Decision.TL, MotorCommand(50, 120, 1, 1)),
    ],
)
def test_linear_displacement_by_tables_4_and_5_always_forward(
    executive: Executive, side: tuple[int, int], decision: Decision, command: MotorCommand
) -> None:
    assert executive.linear(frame(side=side)) == (command, decision)


@pytest.mark.parametrize(
    "front,blocked",
    [
        ((59, 500), True),
        ((500, 59), True),
        ((0, 0), True),
        ((60, 60), False),
        ((60, 2000), False),
    ],
)
def test_a_front_reading_of_59_us_stops_the_robot_60_does_not(
    executive: Executive, front: tuple[int, int], blocked: bool
) -> None:
    assert executive.front_blocked(frame(front=front)) is blocked


def landmark_frame(side: tuple[int, int], y_uT: int) -> ControlFrame:
    return ControlFrame(td_us=(500, 500, *side), mag_uT=(0, y_uT, -45), enc_left=0, enc_right=0)


def test_passing_a_post_with_a_landmark_below_keeps_direction() -> None:
    # The leading side sensor glints on its post (0-39 us) while the other sees open space:
    # Table 4 reads "close to the right, turn left"; over a landmark the robot keeps direction.
    holding = built(paper_tables())
    literal = built(dataclasses.replace(paper_tables(), hold_at_borders=False))
    assert holding.linear(landmark_frame((300, 10), -400))[1] is Decision.KD
    assert literal.linear(landmark_frame((300, 10), -400))[1] is Decision.TL
    # away from a landmark the same readings steer as Table 4 says
    assert holding.linear(landmark_frame((300, 10), 20))[1] is Decision.TL
