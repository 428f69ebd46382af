"""``ControllerParams`` from the composed config: the one derivation both controllers use.

The thresholds become whole numbers with the comparison unchanged for a flux in whole uT
(y < t exactly when y < ceil(t); z > t exactly when z > floor(t)). The plan request's pulse
count comes from the robot's geometry. Every value must fit the firmware's field.
"""

from __future__ import annotations

import math

from mazebot_lab.config.schema import LocalizationConfig, RobotConfig, RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.actions import DECISIONS, Decision
from mazebot_lab.robot.params import MAX_BINS, ControllerParams, Strategy
from mazebot_lab.robot.tables import FLUX_RANGE_UT, ControlTables

SIDE_SENSORS = ("side_left", "side_right")
STRATEGIES = {"y_and_posts": Strategy.Y_AND_POSTS, "y_and_z": Strategy.Y_AND_Z}
UINT16_MAX = 65535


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
    posts' readings, a yaw of atan(g/2 * pulse / b) for the baseline b
    (``controller.heading_baseline_m``); one tick of TL or TR turns
    ``correction_deg_per_tick``. A side sensor looks square out of the body, so its beam
    turns with the body: at a yaw psi the left beam meets its post's face (y_f from the
    line) y_f * tan(psi) later and the right beam as much earlier, whatever the sensors' own
    spacing, so b is near the distance between the posts' faces (2 y_f), not between the
    sensors (calibration/heading.py measures b in the model).
    """
    if not tables.heading_from_posts or localization.strategy != "y_and_posts":
        return 0  # y_and_z reads no posts
    if localization.post_pairing != "within_dip":
        raise ConfigError(
            "controller.heading_from_posts needs each post's own reading: "
            f"localization.post_pairing=within_dip, not {localization.post_pairing}"
        )
    yaw_deg = math.degrees(math.atan(pulse_length_m(robot) / 2 / tables.heading_baseline_m))
    return round(256 * yaw_deg / tables.correction_deg_per_tick)


def _flux_limit(name: str, value: float) -> None:
    if not -FLUX_RANGE_UT < value < FLUX_RANGE_UT:
        raise ConfigError(
            f"{name} {value} is outside the magnetometer's range "
            f"(-{FLUX_RANGE_UT:g}, {FLUX_RANGE_UT:g})"
        )


def _uint16(name: str, value: int) -> int:
    if not 0 <= value <= UINT16_MAX:
        raise ConfigError(f"{name} {value} does not fit the firmware's 16-bit field (0..65535)")
    return value


def controller_params(
    tables: ControlTables, localization: LocalizationConfig, robot: RobotConfig
) -> ControllerParams:
    """The integer parameters of the onboard controller; ConfigError names a bad value."""
    # The choices are the schema's Enums and min_pulses_between_borders has its range
    # (config/ranges.py): composition has checked them. The magnetometer's range is the
    # firmware's int16 limit, which no config range states.
    strategy_name = str(localization.strategy)
    z = localization.z_threshold_uT
    _flux_limit("localization.z_threshold_uT", z)
    min_pulses = int(localization.min_pulses_between_borders)
    pairing = str(localization.post_pairing)
    border_at = str(localization.border_at)
    combine = str(localization.combine)
    request = plan_request_pulses(robot, tables.plan_request_body_fraction, tables.detection_lead_m)
    if request > tables.entrance_pulses:
        raise ConfigError(
            f"a plan request after {request} pulses past the border would come "
            f"after the entrance ends (controller.entrance_pulses {tables.entrance_pulses})"
        )
    for name, bins in (
        ("controller.linear.td_left_bins_us", tables.td_left_bins_us),
        ("controller.linear.td_right_bins_us", tables.td_right_bins_us),
    ):
        if len(bins) > MAX_BINS:
            raise ConfigError(f"{name} has {len(bins)} bins; the firmware holds at most {MAX_BINS}")
    for turn in tables.spot_turns:
        for side, ne in zip(("left", "right"), turn.pulses, strict=True):
            _uint16(f"controller.spot_turns action {turn.action} pulses {side}", ne)
    if tables.hold_at_borders and Decision.KD not in tables.duty:
        raise ConfigError(
            "controller.hold_at_borders keeps direction (KD) over a landmark, but "
            "controller.linear.duty has no KD"
        )
    strategy = STRATEGIES[strategy_name]
    if strategy is Strategy.Y_AND_Z and combine == "both":
        strategy = Strategy.Y_AND_Z_BOTH
    within_dip = pairing == "within_dip"
    border = tables.border
    return ControllerParams(
        turn_duty=tuple(t.duty for t in tables.spot_turns),
        turn_dir=tuple(t.dir for t in tables.spot_turns),
        turn_pulses=tuple(t.pulses for t in tables.spot_turns),
        left_bin_high_us=tuple(high for _, high in tables.td_left_bins_us),
        right_bin_high_us=tuple(high for _, high in tables.td_right_bins_us),
        decision=tuple(tuple(d.code for d in row) for row in tables.decisions),
        # A decision Table 4 never names may be absent from Table 5: it is never driven.
        linear_duty=tuple(tables.duty.get(d, (0, 0)) for d in DECISIONS),
        forward_dir=tables.forward_dir,
        front_stop_us=tables.front_stop_us,
        entrance_pulses=_uint16("controller.entrance_pulses", tables.entrance_pulses),
        plan_request_pulses=request,
        y_below_uT=math.ceil(border.y_threshold_uT),
        post_left_us=border.post_left_us,
        post_right_us=border.post_right_us,
        strategy=int(strategy),
        within_dip=int(within_dip),
        at_midpoint=int(
            within_dip and strategy is Strategy.Y_AND_POSTS and border_at == "midpoint"
        ),
        z_above_uT=math.floor(z),
        min_pulses_between_borders=_uint16("localization.min_pulses_between_borders", min_pulses),
        turn_settle_ticks=_uint16("controller.turn_settle_ticks", tables.turn_settle_ticks),
        turn_settle_quiet_ticks=_uint16(
            "controller.turn_settle_quiet_ticks", tables.turn_settle_quiet_ticks
        ),
        hold_at_borders=int(tables.hold_at_borders),
        hold_below_uT=math.ceil(tables.hold_below_uT),
        correction_q8=_uint16(
            "controller heading correction gain", correction_q8(tables, localization, robot)
        ),
        max_correction_ticks=_uint16(
            "controller.max_correction_ticks", tables.max_correction_ticks
        ),
    )


def params_from_config(cfg: RunConfig) -> ControllerParams:
    """``controller_params`` of a composed run config."""
    return controller_params(ControlTables.from_config(cfg.controller), cfg.localization, cfg.robot)
