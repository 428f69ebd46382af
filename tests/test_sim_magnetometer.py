"""The magnetometer over the landmarks behaves as sections 3.2 and 6.3 describe."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from calibration_scripts import load

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim.landmarks import landmark_dipoles
from mazebot_lab.sim.magnetometer import Magnetometer, axes_matrix

LENGTH_CELLS = 4


table3 = load("table3")


@pytest.fixture(scope="module")
def cfg() -> RunConfig:
    run: RunConfig = table3.compose([])
    return run


def magnetometer(cfg: RunConfig, seed: int = 0, **landmarks: Any) -> Magnetometer:
    lm = replace(cfg.landmarks, **landmarks)
    maze = Maze.empty(3, LENGTH_CELLS)
    return Magnetometer(maze, lm, cfg.sensors.magnetometer, cfg.robot, np.random.default_rng(seed))


def drive(mag: Magnetometer, north: bool, lateral_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Robot-centre travel (m) from the first cell's centre and the noise-free field."""
    travel = np.arange(0.0, (LENGTH_CELLS - 1) * CELL_M, 0.001)
    x = np.full(len(travel), 1.5 * CELL_M + lateral_m)
    if north:
        y, theta = 0.5 * CELL_M + travel, np.full(len(travel), math.pi / 2)
    else:
        y, theta = (LENGTH_CELLS - 0.5) * CELL_M - travel, np.full(len(travel), -math.pi / 2)
    return travel, mag.field_uT(np.stack([x, y], axis=1), theta)


def side_sensors_past_border_m(cfg: RunConfig, travel: np.ndarray) -> np.ndarray:
    """How far the side sensors are past the nearest border (m, signed, along travel)."""
    side_x = max(m.x_m for m in cfg.robot.sensors)
    front = travel + 0.5 * CELL_M + side_x
    return (front + CELL_M / 2) % CELL_M - CELL_M / 2


@pytest.mark.parametrize("north", [True, False], ids=["north-bound", "south-bound"])
def test_y_dips_below_minus_300_within_2_cm_of_each_border_crossing(
    cfg: RunConfig, north: bool
) -> None:
    travel, field = drive(magnetometer(cfg), north)
    s = side_sensors_past_border_m(cfg, travel)
    below = field[:, 1] < -300
    assert np.all(np.abs(s[below]) <= 0.025)  # nowhere else
    for k in range(1, LENGTH_CELLS):
        crossing = np.abs(travel - (k * CELL_M - 0.5 * CELL_M - 0.04)) < 0.02
        assert below[crossing].sum() >= 20, k  # at least 2 cm of dip at each border


def test_a_vertical_landmark_dips_before_and_peaks_after_in_both_directions(
    cfg: RunConfig,
) -> None:
    for north in (True, False):
        travel, field = drive(magnetometer(cfg), north)
        first = travel < 0.5 * CELL_M
        y = field[first, 1]
        assert np.argmin(y) < np.argmax(y)  # negative lobe first, positive after


def magnetometer_above_first_border(cfg: RunConfig, north: bool) -> Pose:
    """The pose that puts the magnetometer right above the landmark of border y = 1 cell
    (north-bound) or y = LENGTH_CELLS - 1 cells (south-bound)."""
    if north:
        return Pose(1.5 * CELL_M, CELL_M - cfg.robot.magnetometer_x_m, math.pi / 2)
    return Pose(
        1.5 * CELL_M, (LENGTH_CELLS - 1) * CELL_M + cfg.robot.magnetometer_x_m, -math.pi / 2
    )


def y_uT(mag: Magnetometer, pose: Pose) -> float:
    return float(mag.field_uT(np.array([[pose.x_m, pose.y_m]]), np.array([pose.theta_rad]))[0, 1])


def test_a_horizontal_landmark_flips_sign_with_the_direction_of_travel(cfg: RunConfig) -> None:
    mag = magnetometer(cfg, orientation="across_border")
    assert y_uT(mag, magnetometer_above_first_border(cfg, north=True)) < -300
    assert y_uT(mag, magnetometer_above_first_border(cfg, north=False)) > 300


def test_a_vertical_landmark_reads_near_zero_on_y_right_above_it(cfg: RunConfig) -> None:
    mag = magnetometer(cfg)
    for north in (True, False):
        assert abs(y_uT(mag, magnetometer_above_first_border(cfg, north))) < 40  # Earth's 20


def test_z_peaks_right_above_a_landmark(cfg: RunConfig) -> None:
    mag = magnetometer(cfg)
    above = magnetometer_above_first_border(cfg, north=True)
    rng = np.random.default_rng(0)
    z_above = mag.read(above, rng)[2]
    z_before = mag.read(above._replace(y_m=above.y_m - 0.05), rng)[2]
    assert z_above > 400 > z_before + 300


def magnetometer_past_border_m(cfg: RunConfig, travel: np.ndarray) -> np.ndarray:
    """How far the magnetometer is past the nearest border (m, signed)."""
    at = travel + 0.5 * CELL_M + cfg.robot.magnetometer_x_m
    return (at + CELL_M / 2) % CELL_M - CELL_M / 2


def test_with_clutter_z_shows_peaks_away_from_borders_where_y_stays_above_minus_300(
    cfg: RunConfig,
) -> None:
    plain = magnetometer(cfg)
    travel, quiet = drive(plain, True)
    away = np.abs(magnetometer_past_border_m(cfg, travel)) > 0.06
    z_baseline = np.median(quiet[away, 2])
    assert np.max(np.abs(quiet[away, 2] - z_baseline)) < cfg.localization.z_threshold_uT
    # Clutter lies where it falls: over a few mazes' worth of it, z peaks away from the
    # borders on the driving line, and y stays above -300 wherever it does.
    peaks = 0
    for seed in range(1, 7):
        cluttered = magnetometer(
            cfg, seed=seed, clutter=replace(cfg.landmarks.clutter, sources_per_cell=4.0)
        )
        _, noisy = drive(cluttered, True)
        false_z = np.abs(noisy[away, 2] - z_baseline) > cfg.localization.z_threshold_uT
        peaks += int(false_z.sum())
        assert np.all(noisy[away, 1][false_z] > -300)
    assert peaks > 0


def test_the_sensor_axes_follow_the_config(cfg: RunConfig) -> None:
    assert np.array_equal(axes_matrix(["-y", "x", "z"]), [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    with pytest.raises(ConfigError, match="'w'"):
        axes_matrix(["w", "x", "z"])
    with pytest.raises(ConfigError, match="twice"):
        axes_matrix(["x", "x", "z"])
    # Earth's field alone (20 uT north): facing north it is all on y, facing east on -x
    # (the sensor's x points right, i.e. south when facing east).
    mag = magnetometer(cfg, moment_Am2=0.0)
    f = mag.field_uT(np.array([[0.1, 0.1], [0.1, 0.1]]), np.array([math.pi / 2, 0.0]))
    assert f[0] == pytest.approx([0.0, 20.0, -45.0], abs=1e-9)
    assert f[1] == pytest.approx([-20.0, 0.0, -45.0], abs=1e-9)


def test_a_read_is_the_field_plus_noise_clipped_to_the_range(cfg: RunConfig) -> None:
    mag = magnetometer(cfg)
    rng = np.random.default_rng(0)
    pose = Pose(0.25, 0.31, 0.7)
    exact = mag.field_uT(np.array([[pose.x_m, pose.y_m]]), np.array([pose.theta_rad]))[0]
    reads = np.array([mag.read(pose, rng) for _ in range(400)])
    assert np.all(np.abs(reads) <= cfg.sensors.magnetometer.range_uT)
    assert reads.mean(axis=0) == pytest.approx(exact, abs=1.5)
    assert reads.std(axis=0) == pytest.approx([cfg.sensors.magnetometer.noise_uT] * 3, rel=0.2)


def test_a_16x16_maze_has_a_landmark_on_every_border_and_reads_fast(cfg: RunConfig) -> None:
    maze = Maze.empty(16, 16)
    assert len(landmark_dipoles(maze, cfg.landmarks)) == 544 * cfg.landmarks.segments
    mag = Magnetometer(
        maze, cfg.landmarks, cfg.sensors.magnetometer, cfg.robot, np.random.default_rng(0)
    )
    rng = np.random.default_rng(0)
    poses = [Pose(0.1 + 0.01 * k, 1.0, 0.3) for k in range(200)]
    for pose in poses:  # warm the per-cell buckets
        mag.read(pose, rng)
    import time

    start = time.perf_counter()
    for pose in poses:
        mag.read(pose, rng)
    assert (time.perf_counter() - start) / len(poses) < 500e-6


def test_bad_landmark_settings_name_the_value(cfg: RunConfig) -> None:
    with pytest.raises(ConfigError, match="sideways"):
        magnetometer(cfg, orientation="sideways")
