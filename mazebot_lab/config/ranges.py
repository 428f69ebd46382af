"""The valid range of every config value that has one, checked when the config is built (dry
runs too), so a bad value is one ``error:`` line naming the key, the value and the range."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mazebot_lab.config.schema import RunConfig, Table3Config, Table3Position
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M

INF = math.inf


@dataclass(frozen=True)
class Range:
    """low..high; an open end excludes its bound. A value of None (an optional key) passes."""

    low: float
    high: float = INF
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        if math.isnan(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __str__(self) -> str:
        low = f"{'(' if self.low_open else '['}{self.low:g}"
        high = "inf)" if self.high == INF else f"{self.high:g}{')' if self.high_open else ']'}"
        return f"{low}, {high}"


POSITIVE = Range(0.0, low_open=True)
NON_NEGATIVE = Range(0.0)
FRACTION = Range(0.0, 1.0)
AT_LEAST_ONE = Range(1.0)
PWM_DUTY = Range(0.0, 255.0)
TD_US = Range(0.0, 2000.0)  # a QTR-RC reading (us): 0 up to the 2000 us timeout

RANGES: dict[str, Range] = {
    "seed": NON_NEGATIVE,  # numpy's generators take no negative seed
    "task.max_replans": NON_NEGATIVE,
    "planner.max_dense_vertices": AT_LEAST_ONE,
    "planner.timeout_s": POSITIVE,
    "planner.memory_limit_mb": AT_LEAST_ONE,
    "robot.body_length_m": POSITIVE,
    "robot.body_width_m": POSITIVE,
    "robot.body_height_m": POSITIVE,
    "robot.body_corner_radius_m": NON_NEGATIVE,
    "robot.mass_kg": POSITIVE,
    "robot.wheel_diameter_m": POSITIVE,
    "robot.wheel_track_m": POSITIVE,
    "robot.encoder_counts_per_rev": AT_LEAST_ONE,
    "robot.max_force_n": POSITIVE,
    "robot.max_torque_nm": POSITIVE,
    "robot.motors.max_wheel_speed_mps": POSITIVE,
    "robot.motors.dead_zone_duty": Range(0.0, 254.0),
    "robot.motors.time_constant_s": POSITIVE,
    "robot.motors.left_gain": POSITIVE,
    "robot.motors.right_gain": POSITIVE,
    "robot.motors.battery_level": Range(0.0, 1.0, low_open=True),
    "robot.motors.coast_time_constant_s": POSITIVE,
    "sensors.reflectance.on_and_off_pairs": AT_LEAST_ONE,
    "sensors.reflectance.charge_time_us": NON_NEGATIVE,
    "sensors.reflectance.timeout_us": POSITIVE,
    "sensors.reflectance.resolution_us": POSITIVE,
    "sensors.reflectance.read_noise_us": NON_NEGATIVE,
    "sensors.reflectance.gain_spread": Range(0.0, 1.0, high_open=True),
    "sensors.reflectance.max_range_m": POSITIVE,
    "sensors.reflectance.beam_half_angle_rad": Range(0.0, math.pi / 2, high_open=True),
    "sensors.reflectance.n_rays": AT_LEAST_ONE,
    "sensors.reflectance.partition_linear_max_cm": POSITIVE,
    "sensors.reflectance.post_spread_us": NON_NEGATIVE,
    "sensors.reflectance.post_glint_range_m": POSITIVE,
    "sensors.reflectance.post_specular_width_rad": POSITIVE,
    "sensors.magnetometer.read_time_us": NON_NEGATIVE,
    "sensors.magnetometer.noise_uT": NON_NEGATIVE,
    "sensors.magnetometer.range_uT": POSITIVE,
    "sensors.encoders.poll_rate_hz": POSITIVE,
    "sensors.encoders.slip": Range(0.0, 1.0, high_open=True),
    "sensors.camera.rate_hz": POSITIVE,
    "sensors.camera.position_noise_m": NON_NEGATIVE,
    "sensors.camera.heading_noise_rad": NON_NEGATIVE,
    "sensors.camera.cell_tolerance_m": NON_NEGATIVE,
    "sensors.camera.image_log_hz": NON_NEGATIVE,
    "sensors.table3.close_gap_m": POSITIVE,
    "lighting.ambient_td_us": POSITIVE,
    "lighting.sensor_spread": Range(0.0, 1.0, high_open=True),
    "lighting.direct_td_us": POSITIVE,
    "lighting.direct_half_power_rad": POSITIVE,
    "lighting.wall_height_m": NON_NEGATIVE,
    "lighting.flicker_hz": NON_NEGATIVE,
    "lighting.flicker_depth": FRACTION,
    "landmarks.depth_m": NON_NEGATIVE,
    "landmarks.length_m": Range(0.0, CELL_M, high_open=True),  # within a border's length
    "landmarks.segments": AT_LEAST_ONE,
    "landmarks.clutter.sources_per_cell": NON_NEGATIVE,
    "landmarks.clutter.moment_Am2": NON_NEGATIVE,
    "landmarks.clutter.depth_m": NON_NEGATIVE,
    "landmarks.clutter.tilt_rad": NON_NEGATIVE,
    "controller.loop_rate_hz": POSITIVE,
    "controller.front_stop_us": TD_US,
    "controller.entrance_pulses": AT_LEAST_ONE,
    "controller.plan_request_body_fraction": Range(0.0, 1.0, low_open=True, high_open=True),
    "controller.detection_lead_m": NON_NEGATIVE,
    "controller.correction_deg_per_tick": POSITIVE,
    "controller.heading_baseline_m": POSITIVE,
    "controller.max_correction_ticks": NON_NEGATIVE,
    "controller.turn_settle_ticks": NON_NEGATIVE,
    "controller.turn_settle_quiet_ticks": AT_LEAST_ONE,
    "localization.min_pulses_between_borders": NON_NEGATIVE,
    "backend.physics_rate_hz": POSITIVE,
    "backend.max_sim_time_s": POSITIVE,
    "backend.link.latency_s": NON_NEGATIVE,
    "backend.link.loss_rate": FRACTION,
    "backend.link.corruption_rate": FRACTION,
    "backend.link.telemetry_every": Range(0.0, 255.0),
    "backend.link.tx_budget": Range(0.0, 65535.0),
    "backend.link.watchdog_s": Range(0.0, 65.0),
    "backend.link.silence_s": POSITIVE,
    "backend.link.heartbeat_s": Range(0.0, 65.0, low_open=True),
    "backend.link.resend_s": Range(0.0, 65.0, low_open=True),
    "backend.link.max_resends": Range(0.0, 255.0),
    "backend.baudrate": AT_LEAST_ONE,
    "backend.connect_timeout_s": POSITIVE,
    "backend.connect_attempts": AT_LEAST_ONE,
    "backend.retry_delay_s": NON_NEGATIVE,
    "backend.max_robot_resets": NON_NEGATIVE,
    "backend.standin_speed": POSITIVE,
}


def value_at(cfg: object, key: str) -> object:
    for part in key.split("."):
        cfg = getattr(cfg, part)
    return cfg


def check_ranges(cfg: RunConfig) -> None:
    """Raise ConfigError for the first value outside its range."""
    for key, valid in RANGES.items():
        value = value_at(cfg, key)
        if value is None:
            continue
        assert isinstance(value, (int, float)), key  # the schema types these keys
        if value not in valid:
            raise ConfigError(f"{key}={value!r} is outside its range {valid}")
    check_table3(cfg.sensors.table3)


def check_table3(table: Table3Config, key: str = "sensors.table3") -> None:
    """One row for each pair of partitions and each position, its intervals [low, high]
    within a reading's 0..2000 us."""
    seen: set[tuple[int, int, str]] = set()
    for i, row in enumerate(table.rows):
        where = f"{key}.rows[{i}]"
        if len(row.partitions) != 2 or any(p not in (0, 1) for p in row.partitions):
            raise ConfigError(f"{where}.partitions={row.partitions} is not [pL, pR] of 0 or 1")
        for side in ("td_left_us", "td_right_us"):
            interval = getattr(row, side)
            if (
                len(interval) != 2
                or interval[0] > interval[1]
                or not all(v in TD_US for v in interval)
            ):
                raise ConfigError(f"{where}.{side}={interval} is not [low, high] within {TD_US} us")
        cell = (row.partitions[0], row.partitions[1], str(row.position))
        if cell in seen:
            raise ConfigError(f"{where}: a second row for partitions {row.partitions} {cell[2]}")
        seen.add(cell)
    wanted = {(pl, pr, str(pos)) for pl in (0, 1) for pr in (0, 1) for pos in Table3Position}
    if seen != wanted:
        absent = sorted(wanted - seen)[0]
        raise ConfigError(f"{key}.rows has no row for partitions {list(absent[:2])} {absent[2]}")
