"""The overhead camera: the robot's pose with noise, mapped to the nearest cell centre."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from composed import compose_run

from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.sim.camera import observe

# the shipped rate and tolerance; the noise this test measures set here
CFG = dataclasses.replace(
    compose_run().sensors.camera, rate_hz=10.0, position_noise_m=0.003, heading_noise_rad=0.02
)


def test_camera_noise_has_the_configured_sd() -> None:
    rng = np.random.default_rng(1)
    truth = Pose(0.3, 0.4, 0.5)
    readings = [observe(truth, 0.0, CFG, rng).pose for _ in range(4000)]
    x = np.array([p.x_m for p in readings]) - truth.x_m
    y = np.array([p.y_m for p in readings]) - truth.y_m
    theta = np.array([p.theta_rad for p in readings]) - truth.theta_rad
    assert np.std(x) == pytest.approx(0.003, rel=0.05)
    assert np.std(y) == pytest.approx(0.003, rel=0.05)
    assert np.std(theta) == pytest.approx(0.02, rel=0.05)
    assert abs(np.mean(x)) < 0.0003


def test_the_robot_maps_to_the_cell_whose_centre_is_nearest() -> None:
    rng = np.random.default_rng(2)
    reading = observe(Pose(2.5 * CELL_M + 0.05, 1.5 * CELL_M - 0.05, 0.0), 1.0, CFG, rng)
    assert reading.cell == (2, 1)
    assert reading.t_s == 1.0


def test_the_reported_heading_stays_in_minus_pi_to_pi() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        theta = observe(Pose(0.1, 0.1, math.pi - 0.001), 0.0, CFG, rng).pose.theta_rad
        assert -math.pi <= theta <= math.pi
