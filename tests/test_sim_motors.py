"""The motor model: duty and direction to wheel rim speed (paper section 6.1)."""

from __future__ import annotations

import dataclasses
import math

import pytest
from composed import compose_run

from mazebot_lab.config.schema import MotorConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.frames import STOP, MotorCommand
from mazebot_lab.sim.motors import (
    MotorState,
    check_command,
    check_motor_config,
    motor_step,
    target_speed_mps,
)

PAPER = compose_run().robot.motors  # conf/robot/paper.yaml's


def run(state: MotorState, cmd: MotorCommand, seconds: float, cfg: MotorConfig) -> MotorState:
    for _ in range(round(seconds / 0.002)):
        state = motor_step(state, cmd, 0.002, cfg)
    return state


def test_duty_90_drives_between_10_and_15_cm_per_second() -> None:
    state = run(MotorState(), MotorCommand(90, 90, 1, 1), 1.0, PAPER)
    assert 0.10 <= state.left_mps <= 0.15
    assert state.right_mps == pytest.approx(state.left_mps)


def test_rd_0_turns_the_wheel_backward() -> None:
    state = run(MotorState(), MotorCommand(90, 90, 0, 1), 1.0, PAPER)
    assert state.left_mps == pytest.approx(-state.right_mps)
    assert state.left_mps < 0


def test_duty_at_or_below_the_dead_zone_does_not_turn_the_wheel() -> None:
    assert target_speed_mps(25, 1, 1.0, PAPER) == 0.0
    state = run(MotorState(), MotorCommand(20, 25, 1, 1), 1.0, PAPER)
    assert state == MotorState(0.0, 0.0)


def test_the_speed_follows_a_first_order_lag() -> None:
    target = target_speed_mps(90, 1, 1.0, PAPER)
    state = run(MotorState(), MotorCommand(90, 90, 1, 1), PAPER.time_constant_s, PAPER)
    assert state.left_mps == pytest.approx(target * (1 - math.exp(-1)), rel=1e-6)


def test_one_long_step_equals_many_short_ones() -> None:
    cmd = MotorCommand(200, 60, 1, 0)
    one = motor_step(MotorState(0.05, 0.1), cmd, 0.05, PAPER)
    many = run(MotorState(0.05, 0.1), cmd, 0.05, PAPER)
    assert one.left_mps == pytest.approx(many.left_mps)
    assert one.right_mps == pytest.approx(many.right_mps)


def test_after_duty_0_the_wheel_coasts_slower_than_it_brakes_in_the_dead_zone() -> None:
    moving = run(MotorState(), MotorCommand(90, 90, 1, 1), 1.0, PAPER)
    coasting = run(moving, STOP, PAPER.coast_time_constant_s, PAPER)
    held = run(moving, MotorCommand(10, 10, 1, 1), PAPER.coast_time_constant_s, PAPER)
    assert 0 < held.left_mps < coasting.left_mps < moving.left_mps
    assert coasting.left_mps == pytest.approx(moving.left_mps * math.exp(-1), rel=1e-6)
    assert run(coasting, STOP, 2.0, PAPER).left_mps < 1e-4


def test_left_right_gain_asymmetry_and_battery_level() -> None:
    full_battery = dataclasses.replace(PAPER, battery_level=1.0)
    cfg = dataclasses.replace(full_battery, left_gain=0.95, right_gain=1.0, battery_level=0.8)
    left = target_speed_mps(90, 1, cfg.left_gain, cfg)
    right = target_speed_mps(90, 1, cfg.right_gain, cfg)
    full = target_speed_mps(90, 1, 1.0, full_battery)
    assert left == pytest.approx(0.95 * right)
    assert right == pytest.approx(0.8 * full)


@pytest.mark.parametrize(
    "cmd,bad",
    [
        (MotorCommand(256, 0, 1, 1), "duty_left 256"),
        (MotorCommand(0, -1, 1, 1), "duty_right -1"),
        (MotorCommand(0, 0, 2, 1), "dir_left 2"),
    ],
)
def test_a_command_the_pins_cannot_carry_is_refused_by_value(cmd: MotorCommand, bad: str) -> None:
    with pytest.raises(ValueError, match=bad):
        check_command(cmd)


def test_a_motor_time_constant_of_zero_is_refused_by_value() -> None:
    with pytest.raises(ConfigError, match=r"coast_time_constant_s 0\.0"):
        check_motor_config(dataclasses.replace(PAPER, coast_time_constant_s=0.0))
