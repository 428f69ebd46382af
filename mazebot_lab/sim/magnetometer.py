"""The HMC5883L magnetometer over the maze's magnetic landmarks.

The reading is the field of every dipole below the floor at the sensor,

    B = mu0 / (4 pi) * (3 (m . r_hat) r_hat - m) / r^3,

plus Earth's field, turned into the sensor's axes, plus the sensor's constant offset (the robot's
own hard iron) and noise, clipped to the range.
Only sources within two cells matter (a 0.3 A m^2 landmark gives about 1 uT at 0.37 m),
so the dipoles are bucketed per cell once and a read sums a few dozen of them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import LandmarksConfig, MagnetometerConfig, RobotConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim import _kernels
from mazebot_lab.sim.landmarks import Dipoles, maze_dipoles

FloatArray = npt.NDArray[np.float64]
MU0_OVER_4PI = 1.0e-7  # T m / A
REACH_CELLS = 2  # sources farther than this many cells are left out
_AXES = {"x": 0, "y": 1, "z": 2}


def dipole_field_uT(points_m: FloatArray, dipoles: Dipoles) -> FloatArray:
    """The summed field (uT, maze frame) of ``dipoles`` at ``points_m`` (P, 3) -> (P, 3)."""
    r = points_m[:, None, :] - dipoles.position_m[None, :, :]  # (P, N, 3)
    r2 = np.einsum("pnk,pnk->pn", r, r)
    inv_r = 1.0 / np.sqrt(r2)
    inv_r3 = inv_r**3
    m_dot_r = np.einsum("pnk,nk->pn", r, dipoles.moment_Am2)
    field = 3.0 * (m_dot_r * inv_r3 * inv_r * inv_r)[:, :, None] * r - (
        inv_r3[:, :, None] * dipoles.moment_Am2[None, :, :]
    )
    total: FloatArray = MU0_OVER_4PI * 1.0e6 * field.sum(axis=1)
    return total


def axes_matrix(axes: list[str]) -> FloatArray:
    """Rows: the sensor's x, y, z as robot-frame unit vectors, from e.g. ["-y", "x", "z"]."""
    if len(axes) != 3:
        raise ConfigError(f"robot.magnetometer_axes={axes} must name 3 axes")
    rows = np.zeros((3, 3))
    for i, name in enumerate(axes):
        text = name.strip().lower()
        sign = -1.0 if text.startswith("-") else 1.0
        axis = text.lstrip("+-")
        if axis not in _AXES:
            raise ConfigError(
                f"robot.magnetometer_axes[{i}]={name!r} is not one of x, y, z, -x, -y, -z"
            )
        rows[i, _AXES[axis]] = sign
    if abs(abs(np.linalg.det(rows)) - 1.0) > 1e-9:
        raise ConfigError(f"robot.magnetometer_axes={axes} names an axis twice")
    return rows


class Magnetometer:
    """The robot's magnetometer in a maze with landmarks (and clutter, drawn once)."""

    def __init__(
        self,
        maze: Maze,
        landmarks: LandmarksConfig,
        cfg: MagnetometerConfig,
        robot: RobotConfig,
        rng: np.random.Generator,
    ) -> None:
        if len(landmarks.earth_field_uT) != 3:
            raise ConfigError(
                f"landmarks.earth_field_uT={landmarks.earth_field_uT} must have 3 components"
            )
        if len(cfg.offset_uT) != 3:
            raise ConfigError(
                f"sensors.magnetometer.offset_uT={cfg.offset_uT} must have 3 components"
            )
        self.cfg = cfg
        self.offset_uT = np.asarray(cfg.offset_uT, dtype=float)
        self.dipoles = maze_dipoles(maze, landmarks, rng)
        self.earth_uT = np.asarray(landmarks.earth_field_uT, dtype=float)
        self.axes = axes_matrix(robot.magnetometer_axes)
        # _kernels.magnetometer_reading's constants, in its order
        self._constants = (
            float(robot.magnetometer_height_m),
            *self.earth_uT.tolist(),
            *self.axes.ravel().tolist(),
            *self.offset_uT.tolist(),
            float(cfg.noise_uT),
            float(cfg.range_uT),
        )
        self.mount_xy_m = (robot.magnetometer_x_m, robot.magnetometer_y_m)
        self.height_m = robot.magnetometer_height_m
        cells = np.floor(self.dipoles.position_m[:, :2] / CELL_M).astype(np.int64)
        self._cell_x, self._cell_y = cells[:, 0], cells[:, 1]
        self._blocks: dict[tuple[int, int], Dipoles] = {}

    def sensing_args(self) -> tuple[Any, ...]:
        """The magnetometer's part of ``_kernels.Period.set_sensing``: every dipole with
        its cell, ``read``'s constants, the mount, the cell size and ``REACH_CELLS``."""
        return (
            np.ascontiguousarray(self.dipoles.position_m, dtype=np.float64).ravel(),
            np.ascontiguousarray(self.dipoles.moment_Am2, dtype=np.float64).ravel(),
            np.ascontiguousarray(self._cell_x, dtype=np.int64),
            np.ascontiguousarray(self._cell_y, dtype=np.int64),
            self._constants,
            float(self.mount_xy_m[0]),
            float(self.mount_xy_m[1]),
            CELL_M,
            REACH_CELLS,
        )

    def _near(self, cx: int, cy: int) -> Dipoles:
        block = self._blocks.get((cx, cy))
        if block is None:
            inside = (np.abs(self._cell_x - cx) <= REACH_CELLS) & (
                np.abs(self._cell_y - cy) <= REACH_CELLS
            )
            block = Dipoles(
                np.ascontiguousarray(self.dipoles.position_m[inside]),
                np.ascontiguousarray(self.dipoles.moment_Am2[inside]),
            )
            self._blocks[(cx, cy)] = block
        return block

    def sensor_points_m(self, points_xy: FloatArray, theta_rad: FloatArray) -> FloatArray:
        """The sensor's position (N, 3), maze frame, for robot centres and headings."""
        mx, my = self.mount_xy_m
        c, s = np.cos(theta_rad), np.sin(theta_rad)
        x = points_xy[:, 0] + mx * c - my * s
        y = points_xy[:, 1] + mx * s + my * c
        return np.stack([x, y, np.full(len(x), self.height_m)], axis=1)

    def field_uT(self, points_xy: FloatArray, theta_rad: FloatArray) -> FloatArray:
        """Noise-free, unclipped readings (N, 3) in the sensor's axes, for robot centres
        ``points_xy`` (N, 2) (maze frame, m) and headings ``theta_rad`` (N,)."""
        theta = np.asarray(theta_rad, dtype=float)
        sensor = self.sensor_points_m(np.asarray(points_xy, dtype=float), theta)
        maze_uT = np.tile(self.earth_uT, (len(sensor), 1))
        cell_x = np.floor(sensor[:, 0] / CELL_M).astype(np.int64)
        cell_y = np.floor(sensor[:, 1] / CELL_M).astype(np.int64)
        for cx, cy in set(zip(cell_x.tolist(), cell_y.tolist(), strict=True)):
            here = (cell_x == cx) & (cell_y == cy)
            near = self._near(cx, cy)
            if len(near):
                maze_uT[here] += dipole_field_uT(sensor[here], near)
        c, s = np.cos(theta), np.sin(theta)
        robot_uT = np.stack(
            [
                maze_uT[:, 0] * c + maze_uT[:, 1] * s,
                -maze_uT[:, 0] * s + maze_uT[:, 1] * c,
                maze_uT[:, 2],
            ],
            axis=1,
        )
        sensor_uT: FloatArray = robot_uT @ self.axes.T + self.offset_uT
        return sensor_uT

    def read(self, pose: Pose, rng: np.random.Generator) -> tuple[float, float, float]:
        """One reading (x_uT, y_uT, z_uT) in the sensor's axes: field + noise, clipped.

        In C (``_kernels.magnetometer_reading``) in ``field_uT``'s order of operations
        (the reference): the same numbers to within rounding (the dipoles' sum is added in
        another order than numpy's products)."""
        mx, my = self.mount_xy_m
        c, s = math.cos(pose.theta_rad), math.sin(pose.theta_rad)
        sx, sy = pose.x_m + mx * c - my * s, pose.y_m + mx * s + my * c
        near = self._near(math.floor(sx / CELL_M), math.floor(sy / CELL_M))
        z0, z1, z2 = rng.standard_normal(3).tolist()
        return _kernels.magnetometer_reading(
            near.position_m, near.moment_Am2, sx, sy, c, s, self._constants, z0, z1, z2
        )
