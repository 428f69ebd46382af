"""Random test scenes for the extractor: a maze, a camera set up by eye, the room, the robot.

The ranges are the issue's: mazes 4x4 to 16x16, the camera tilted up to 10 degrees and
turned up to 10 degrees about the vertical, lamps with a gradient, a sunlit patch, glare.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze

MAX_TILT_RAD = math.radians(10)
MAX_TURN_RAD = math.radians(10)


@dataclass(frozen=True)
class Trial:
    maze: Maze
    camera: OverheadCameraConfig
    robot: Pose


def random_maze(width: int, height: int, rng: np.random.Generator) -> Maze:
    """A closed maze with each inner slot walled with a probability drawn per maze."""
    p = rng.uniform(0.25, 0.6)
    h = rng.random((height + 1, width)) < p
    v = rng.random((height, width + 1)) < p
    h[0, :] = h[height, :] = True
    v[:, 0] = v[:, width] = True
    return Maze(width, height, h, v, name=f"random{width}x{height}")


def random_robot(maze: Maze, rng: np.random.Generator) -> Pose:
    """Inside a cell at any heading, or (one time in four) crossing an open border."""
    x, y = int(rng.integers(maze.width)), int(rng.integers(maze.height))
    cx, cy = (x + 0.5) * CELL_M, (y + 0.5) * CELL_M
    if rng.random() < 0.25:
        if x + 1 < maze.width and not maze.v_walls[y, x + 1]:
            return Pose(cx + CELL_M / 2, cy + rng.uniform(-0.01, 0.01), rng.normal(0, 0.1))
        if y + 1 < maze.height and not maze.h_walls[y + 1, x]:
            theta = math.pi / 2 + rng.normal(0, 0.1)
            return Pose(cx + rng.uniform(-0.01, 0.01), cy + CELL_M / 2, theta)
    # A body turned any way fits in a cell within 15 mm of its centre.
    dx, dy = rng.uniform(-0.015, 0.015, 2)
    return Pose(cx + dx, cy + dy, rng.uniform(-math.pi, math.pi))


def random_camera(
    base: OverheadCameraConfig, maze: Maze, rng: np.random.Generator
) -> OverheadCameraConfig:
    """The base camera hung at a random tilt and turn, in a room with random light."""
    cfg = copy.deepcopy(base)
    mount, scene = cfg.mount, cfg.scene
    mount.height_m = None
    mount.fill_fraction = rng.uniform(0.7, 0.85)
    mount.tilt_rad = rng.uniform(0, MAX_TILT_RAD)
    mount.tilt_azimuth_rad = rng.uniform(-math.pi, math.pi)
    mount.turn_rad = rng.uniform(-MAX_TURN_RAD, MAX_TURN_RAD)
    size = np.array([maze.width, maze.height]) * CELL_M
    scene.gradient = rng.uniform(0, 0.5)
    scene.gradient_azimuth_rad = rng.uniform(-math.pi, math.pi)
    if rng.random() < 0.5:
        scene.sun_gain = rng.uniform(0.8, 2.0)
        scene.sun_x_m, scene.sun_y_m = (float(v) for v in rng.uniform(0, 1, 2) * size)
        scene.sun_size_m = [float(v) for v in rng.uniform(0.3, 0.9, 2)]
        scene.sun_angle_rad = rng.uniform(-math.pi, math.pi)
    if rng.random() < 0.5:
        scene.glare_gain = rng.uniform(0.2, 0.8)
        scene.glare_x_m, scene.glare_y_m = (float(v) for v in rng.uniform(0, 1, 2) * size)
        scene.glare_radius_m = rng.uniform(0.03, 0.08)
    cfg.read_noise_dn = rng.uniform(1.0, 4.0)
    cfg.exposure_dn = rng.uniform(160, 230)
    return cfg


def random_trial(base: OverheadCameraConfig, rng: np.random.Generator) -> Trial:
    width, height = (int(v) for v in rng.integers(4, 17, 2))
    maze = random_maze(width, height, rng)
    return Trial(maze, random_camera(base, maze, rng), random_robot(maze, rng))
