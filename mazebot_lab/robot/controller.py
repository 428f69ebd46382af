"""The onboard controller: supervising and executive levels and border detection, wired.

Pure: ``step(frame, inbox)`` takes one tick's sensor frame and link messages and returns the
motor command and the robot's messages. No physics, no I/O, no clock: the simulator, a log
replay and the firmware's control core all drive the same logic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from mazebot_lab.config.schema import LocalizationConfig, RobotConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.link.messages import HostMessage
from mazebot_lab.robot.executive import Executive
from mazebot_lab.robot.localization import BorderDetector
from mazebot_lab.robot.supervisor import ControllerState, Supervisor, TickOutput
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.sim.frames import SensorFrame

SIDE_SENSORS = ("side_left", "side_right")


def pulse_length_m(robot: RobotConfig) -> float:
    """Wheel travel per encoder pulse (about 1 cm on the paper's robot)."""
    if not robot.wheel_diameter_m > 0 or robot.encoder_counts_per_rev <= 0:
        raise ConfigError(
            f"robot.wheel_diameter_m {robot.wheel_diameter_m} and "
            f"robot.encoder_counts_per_rev {robot.encoder_counts_per_rev} must be > 0"
        )
    return math.pi * robot.wheel_diameter_m / robot.encoder_counts_per_rev


def detection_x_m(robot: RobotConfig) -> float:
    """Where along the body a border is detected: the side sensors' x (ahead of the centre)."""
    xs = [s.x_m for s in robot.sensors if s.name in SIDE_SENSORS]
    if len(xs) != len(SIDE_SENSORS):
        names = [s.name for s in robot.sensors]
        raise ConfigError(
            f"robot.sensors {names} must include {' and '.join(SIDE_SENSORS)} "
            "(the border is detected at the side sensors)"
        )
    return sum(xs) / len(xs)


def plan_request_pulses(robot: RobotConfig, body_fraction: float, lead_m: float) -> int:
    """Pulses past the border until more than ``body_fraction`` of the body is in the new cell.

    The border shows when the side sensors are at most ``lead_m`` short of the border line
    (``controller.detection_lead_m``): the body part inside is then L/2 - x_det - lead, and
    after d more it is that plus d. The encoders are reset at the border wherever the discs
    stand, so the first pulse comes after anywhere between none and one pulse of travel: n
    counted pulses guarantee only n - 1 pulses of travel. The request goes out at the first
    count that guarantees it.
    """
    length_m = robot.body_length_m
    x_det_m = detection_x_m(robot)
    if not length_m > 0 or abs(x_det_m) > length_m / 2:
        raise ConfigError(
            f"robot.body_length_m {length_m} must be > 0 and hold the side sensors "
            f"(x = {x_det_m} m from the centre)"
        )
    if not lead_m >= 0:
        raise ConfigError(f"controller.detection_lead_m {lead_m} must be >= 0")
    still_needed_m = body_fraction * length_m - (length_m / 2 - x_det_m - lead_m)
    if still_needed_m < 0:
        return 0
    return math.floor(still_needed_m / pulse_length_m(robot)) + 2


def correction_q8(
    tables: ControlTables, localization: LocalizationConfig, robot: RobotConfig
) -> int:
    """Heading from the posts: TL/TR ticks per unit of pulse-sum gap, in 1/256 (0: off).

    A gap of g in the left + right pulse sums is g/2 pulses of travel between the two
    posts' readings; the side sensors w apart then lead each other by yaw = atan(g/2 *
    pulse / w), and one tick of TL or TR turns ``correction_deg_per_tick``.
    """
    if not tables.heading_from_posts or localization.strategy != "y_and_posts":
        return 0  # y_and_z reads no posts
    if localization.post_pairing != "within_dip":
        raise ConfigError(
            "controller.heading_from_posts needs each post's own reading: "
            "localization.post_pairing=within_dip, not "
            f"{localization.post_pairing}"
        )
    ys = [s.y_m for s in robot.sensors if s.name in SIDE_SENSORS]
    spacing_m = abs(ys[0] - ys[1])
    if not spacing_m > 0:
        raise ConfigError("robot.sensors: the side sensors must sit apart across the body")
    yaw_deg = math.degrees(math.atan(pulse_length_m(robot) / 2 / spacing_m))
    return round(256 * yaw_deg / tables.correction_deg_per_tick)


class OnboardController:
    """The robot's control logic for one run; build a new one for each run."""

    def __init__(
        self, tables: ControlTables, localization: LocalizationConfig, robot: RobotConfig
    ) -> None:
        request_pulses = plan_request_pulses(
            robot, tables.plan_request_body_fraction, tables.detection_lead_m
        )
        if request_pulses > tables.entrance_pulses:
            raise ConfigError(
                f"a plan request after {request_pulses} pulses past the border would come "
                f"after the entrance ends (controller.entrance_pulses {tables.entrance_pulses})"
            )
        self.plan_request_pulses = request_pulses
        self._supervisor = Supervisor(
            Executive(tables),
            BorderDetector.from_config(tables.border, localization),
            entrance_pulses=tables.entrance_pulses,
            plan_request_pulses=request_pulses,
            turn_settle_ticks=tables.turn_settle_ticks,
            turn_settle_quiet_ticks=tables.turn_settle_quiet_ticks,
            correction_q8=correction_q8(tables, localization, robot),
            max_correction_ticks=tables.max_correction_ticks,
        )

    def step(self, frame: SensorFrame, inbox: Sequence[HostMessage]) -> TickOutput:
        """One control tick (20 Hz on the robot)."""
        return self._supervisor.step(frame, inbox)

    @property
    def state(self) -> ControllerState:
        """A copy of the controller's state."""
        return self._supervisor.state

    def snapshot(self) -> ControllerState:
        """A copy of the controller's state (the same as ``state``)."""
        return self._supervisor.state
