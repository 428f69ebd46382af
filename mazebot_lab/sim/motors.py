"""The two DC gear motors behind the L293D drivers: duty and direction to wheel rim speed.

Steady state: v = max_wheel_speed * battery * gain * (D - dead_zone) / (255 - dead_zone),
signed by rd (1 forward, 0 backward); at or below the dead zone the motor cannot overcome
its friction and stops. The speed follows the target with a first-order lag. With D = 0
the driver's outputs float and the wheel coasts down with a slower time constant.

The paper gives no speed; the paper profile assumes 0.40 m/s at D = 255 with a dead zone of
25, so D = 90 drives about 0.11 m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mazebot_lab.config.schema import MotorConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.frames import NO_LIMIT, MotorCommand

DUTY_MAX = 255


@dataclass(frozen=True, slots=True)
class MotorState:
    """Each wheel's rim speed, m/s, + forward."""

    left_mps: float = 0.0
    right_mps: float = 0.0


def check_motor_config(cfg: MotorConfig) -> None:
    """Reject motor constants the model cannot run with, naming the bad value."""
    for name in ("time_constant_s", "coast_time_constant_s"):
        if not getattr(cfg, name) > 0:
            raise ConfigError(f"robot.motors.{name} {getattr(cfg, name)} must be positive")
    if not 0 <= cfg.dead_zone_duty < DUTY_MAX:
        raise ConfigError(f"robot.motors.dead_zone_duty {cfg.dead_zone_duty} is outside 0..254")


def check_command(cmd: MotorCommand) -> None:
    """Reject a command the driver pins cannot carry, naming the bad value."""
    for name, duty in (("duty_left", cmd.duty_left), ("duty_right", cmd.duty_right)):
        if not 0 <= duty <= DUTY_MAX:
            raise ValueError(f"{name} {duty} is outside 0..{DUTY_MAX}")
    for name, rd in (("dir_left", cmd.dir_left), ("dir_right", cmd.dir_right)):
        if rd not in (0, 1):
            raise ValueError(f"{name} {rd} is not 0 or 1")
    limits = (
        ("stop_left_at", cmd.stop_left_at),
        ("stop_right_at", cmd.stop_right_at),
        ("stop_sum_at", cmd.stop_sum_at),
    )
    for name, limit in limits:
        if limit < NO_LIMIT:
            raise ValueError(f"{name} {limit} is neither a pulse count nor {NO_LIMIT} (none)")


def target_speed_mps(duty: int, rd: int, gain: float, cfg: MotorConfig) -> float:
    """The steady rim speed one side settles at for a duty and direction, m/s."""
    if duty <= cfg.dead_zone_duty:
        return 0.0
    fraction = (duty - cfg.dead_zone_duty) / (DUTY_MAX - cfg.dead_zone_duty)
    speed_mps = cfg.max_wheel_speed_mps * cfg.battery_level * gain * fraction
    return speed_mps if rd == 1 else -speed_mps


def _side_speeds(
    v_mps: float, duty: int, rd: int, gain: float, dt_s: float, steps: int, cfg: MotorConfig
) -> list[float]:
    tau_s = cfg.coast_time_constant_s if duty == 0 else cfg.time_constant_s
    target_mps = target_speed_mps(duty, rd, gain, cfg)
    # Exact for a command held over dt_s, so any step size gives the same trajectory.
    decay = math.exp(-dt_s / tau_s)
    speeds = []
    for _ in range(steps):
        v_mps = target_mps + (v_mps - target_mps) * decay
        speeds.append(v_mps)
    return speeds


def motor_steps(
    state: MotorState, cmd: MotorCommand, dt_s: float, steps: int, cfg: MotorConfig
) -> tuple[list[float], list[float]]:
    """Each wheel's speed (m/s) after each of ``steps`` steps of ``dt_s`` holding ``cmd``."""
    return (
        _side_speeds(state.left_mps, cmd.duty_left, cmd.dir_left, cfg.left_gain, dt_s, steps, cfg),
        _side_speeds(
            state.right_mps, cmd.duty_right, cmd.dir_right, cfg.right_gain, dt_s, steps, cfg
        ),
    )


def motor_step(state: MotorState, cmd: MotorCommand, dt_s: float, cfg: MotorConfig) -> MotorState:
    """Both wheels' speeds after holding ``cmd`` for ``dt_s`` seconds."""
    (left_mps,), (right_mps,) = motor_steps(state, cmd, dt_s, 1, cfg)
    return MotorState(left_mps, right_mps)
