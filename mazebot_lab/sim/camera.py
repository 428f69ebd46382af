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
    dx_m, dy_m, dtheta_rad = rng.normal(
        0.0, (cfg.position_noise_m, cfg.position_noise_m, cfg.heading_noise_rad)
    )
    pose = Pose(
        truth.x_m + float(dx_m),
        truth.y_m + float(dy_m),
        math.remainder(truth.theta_rad + float(dtheta_rad), math.tau),
    )
    return CameraReading(t_s, pose, nearest_cell(pose.x_m, pose.y_m))
