"""The overhead camera: the robot's pose with Gaussian noise, and the cell it maps to."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mazebot_lab.config.schema import CameraConfig
from mazebot_lab.geometry import Cell, Pose, nearest_cell


@dataclass(frozen=True, slots=True)
class CameraReading:
    """One camera frame: the pose as the camera sees it and the nearest cell centre."""

    t_s: float
    pose: Pose
    cell: Cell


def observe(truth: Pose, t_s: float, cfg: CameraConfig, rng: np.random.Generator) -> CameraReading:
    """What the camera reports for the robot at ``truth`` (theta wrapped to [-pi, pi])."""
    # rng.normal(0, sigmas) draws these very numbers (0 + sigma z), at a ninth of the cost
    z_x, z_y, z_theta = rng.standard_normal(3).tolist()
    return observe_drawn(truth, t_s, cfg, (z_x, z_y, z_theta))


def observe_drawn(
    truth: Pose, t_s: float, cfg: CameraConfig, z: tuple[float, float, float]
) -> CameraReading:
    """``observe`` from its three standard normal draws ``z`` (x, y, heading)."""
    z_x, z_y, z_theta = z
    pose = Pose(
        truth.x_m + cfg.position_noise_m * z_x,
        truth.y_m + cfg.position_noise_m * z_y,
        math.remainder(truth.theta_rad + cfg.heading_noise_rad * z_theta, math.tau),
    )
    return CameraReading(t_s, pose, nearest_cell(pose.x_m, pose.y_m))
