"""A pinhole camera with lens distortion, placed above the maze (OpenCV's conventions).

World = the maze frame of DESIGN section 3 with z up (metres). The camera's axes are
OpenCV's: x along image rows (right), y down the image, z along the optical axis. With no
tilt and no turn the image's top edge is north and its right edge east.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import WALL_HEIGHT_M

Array = npt.NDArray[np.float64]

# World to camera for a camera looking straight down, image top = north.
_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True)
class Intrinsics:
    """Camera matrix, distortion (k1, k2, p1, p2, k3) and image size."""

    matrix: Array
    distortion: Array
    width_px: int
    height_px: int

    @classmethod
    def from_config(cls, cfg: OverheadCameraConfig) -> Intrinsics:
        if cfg.width_px < 16 or cfg.height_px < 16:
            raise ConfigError(f"camera size {cfg.width_px}x{cfg.height_px} px is too small")
        if not cfg.focal_px > 0:
            raise ConfigError(f"camera.focal_px {cfg.focal_px} must be positive")
        if len(cfg.distortion) != 5:
            raise ConfigError(
                f"camera.distortion has {len(cfg.distortion)} values, expected 5 "
                "(k1, k2, p1, p2, k3)"
            )
        if cfg.principal_px is None:
            cx, cy = (cfg.width_px - 1) / 2, (cfg.height_px - 1) / 2
        elif len(cfg.principal_px) == 2:
            cx, cy = cfg.principal_px
        else:
            raise ConfigError(f"camera.principal_px {cfg.principal_px} must be [cx, cy]")
        f = cfg.focal_px
        matrix = np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])
        return cls(matrix, np.array(cfg.distortion, dtype=float), cfg.width_px, cfg.height_px)

    def scaled_to(self, width_px: int, height_px: int) -> Intrinsics:
        """The same lens at another resolution of the same sensor."""
        sx, sy = width_px / self.width_px, height_px / self.height_px
        matrix = self.matrix.copy()
        matrix[0] *= sx
        matrix[1] *= sy
        return Intrinsics(matrix, self.distortion, width_px, height_px)

    def undistort(self, px: Array) -> Array:
        """Image points (N, 2) in pixels of the ideal (distortion-free) pinhole image."""
        pts = np.asarray(px, dtype=np.float64).reshape(-1, 1, 2)
        out = cv2.undistortPoints(pts, self.matrix, self.distortion, P=self.matrix)
        return np.asarray(out, dtype=np.float64).reshape(-1, 2)

    def distort(self, ideal_px: Array) -> Array:
        """Ideal pinhole pixels (N, 2) to where the lens puts them."""
        pts = np.asarray(ideal_px, dtype=np.float64).reshape(-1, 2)
        f = np.array([self.matrix[0, 0], self.matrix[1, 1]])
        c = self.matrix[:2, 2]
        xy = (pts - c) / f
        k1, k2, p1, p2, k3 = self.distortion
        x, y = xy[:, 0], xy[:, 1]
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.asarray(np.stack([xd, yd], axis=1) * f + c, dtype=np.float64)


@dataclass(frozen=True)
class CameraPose:
    """World to camera: p_cam = rotation @ p_world + translation."""

    rotation: Array
    translation: Array

    @property
    def centre_m(self) -> Array:
        return np.asarray(-self.rotation.T @ self.translation, dtype=np.float64)

    @classmethod
    def from_rvec(cls, rvec: Array, tvec: Array) -> CameraPose:
        rotation, _ = cv2.Rodrigues(np.asarray(rvec, dtype=np.float64))
        return cls(np.asarray(rotation), np.asarray(tvec, dtype=np.float64).reshape(3))


def _rotation(axis: tuple[float, float, float], angle_rad: float) -> Array:
    rotation, _ = cv2.Rodrigues(np.array(axis, dtype=np.float64) * angle_rad)
    return np.asarray(rotation)


def mount_pose(
    cfg: OverheadCameraConfig, intrinsics: Intrinsics, maze_size_m: tuple[float, float]
) -> CameraPose:
    """The camera's pose from its mount config, for a maze of ``maze_size_m`` (x, y)."""
    mount = cfg.mount
    for key in ("tilt_rad", "turn_rad"):
        if abs(getattr(mount, key)) > math.radians(30):
            raise ConfigError(f"camera.mount.{key} {getattr(mount, key)} is beyond 30 degrees")
    if mount.height_m is None:
        if not 0 < mount.fill_fraction <= 1:
            raise ConfigError(f"camera.mount.fill_fraction {mount.fill_fraction} is not in (0, 1]")
        f = intrinsics.matrix[0, 0]
        span_m = max(maze_size_m[0] / intrinsics.width_px, maze_size_m[1] / intrinsics.height_px)
        height_m = WALL_HEIGHT_M + f * span_m / mount.fill_fraction
    else:
        height_m = mount.height_m
        if not height_m > WALL_HEIGHT_M + 0.1:
            raise ConfigError(f"camera.mount.height_m {height_m} is not above the walls")
    lean = (math.cos(mount.tilt_azimuth_rad), math.sin(mount.tilt_azimuth_rad), 0.0)
    # Rotating the downward axis toward ``lean``: about the horizontal axis down x lean.
    tilt_axis = (lean[1], -lean[0], 0.0)
    cam_to_world = (
        _rotation(tilt_axis, mount.tilt_rad) @ _rotation((0, 0, 1), mount.turn_rad) @ _DOWN.T
    )
    if mount.x_m is None or mount.y_m is None:
        reach_m = height_m * math.tan(mount.tilt_rad)
        x_m = maze_size_m[0] / 2 - reach_m * lean[0]
        y_m = maze_size_m[1] / 2 - reach_m * lean[1]
    else:
        x_m, y_m = mount.x_m, mount.y_m
    centre = np.array([x_m, y_m, height_m])
    rotation = cam_to_world.T
    return CameraPose(rotation, -rotation @ centre)


def project_ideal(pose: CameraPose, intrinsics: Intrinsics, points_m: Array) -> Array:
    """World points (N, 3) to ideal pinhole pixels (N, 2)."""
    cam = points_m.reshape(-1, 3) @ pose.rotation.T + pose.translation
    uv = cam @ intrinsics.matrix.T
    return np.asarray(uv[:, :2] / uv[:, 2:3], dtype=np.float64)


def project(pose: CameraPose, intrinsics: Intrinsics, points_m: Array) -> Array:
    """World points (N, 3) to image pixels (N, 2), through the lens."""
    return intrinsics.distort(project_ideal(pose, intrinsics, points_m))


def ideal_to_plane(pose: CameraPose, intrinsics: Intrinsics, ideal_px: Array, z_m: float) -> Array:
    """Where the rays through ideal pixels (N, 2) meet the horizontal plane at ``z_m`` (N, 2)."""
    pts = np.asarray(ideal_px, dtype=np.float64).reshape(-1, 2)
    rays_cam = np.linalg.solve(intrinsics.matrix, np.vstack([pts.T, np.ones(len(pts))]))
    rays = (pose.rotation.T @ rays_cam).T
    centre = pose.centre_m
    t = (z_m - centre[2]) / rays[:, 2]
    return np.asarray(centre[:2] + rays[:, :2] * t[:, None], dtype=np.float64)


def smooth_maps(
    to_px: Callable[[Array], Array], shape: tuple[int, int], step: int = 8
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """cv2.remap maps of ``shape`` (rows, cols) from a smooth mapping of (col, row) indices.

    ``to_px`` is evaluated on every ``step``-th node only and interpolated in between:
    perspective and lens are smooth on that scale, and a map of a whole maze is 64 times
    cheaper.
    """
    rows, cols = shape
    n_r, n_c = -(-(rows - 1) // step) + 1, -(-(cols - 1) // step) + 1
    c, r = np.meshgrid(np.arange(n_c) * step, np.arange(n_r) * step)
    nodes = to_px(np.column_stack([c.ravel(), r.ravel()]).astype(np.float64))
    coarse = nodes.reshape(n_r, n_c, 2).astype(np.float32)
    u = np.repeat((np.arange(cols, dtype=np.float32) / step)[None, :], rows, 0)
    v = np.repeat((np.arange(rows, dtype=np.float32) / step)[:, None], cols, 1)
    map_x = cv2.remap(coarse[..., 0], u, v, cv2.INTER_LINEAR)
    map_y = cv2.remap(coarse[..., 1], u, v, cv2.INTER_LINEAR)
    return np.asarray(map_x, np.float32), np.asarray(map_y, np.float32)


def plane_maps(
    pose: CameraPose,
    intrinsics: Intrinsics,
    corner_xy: tuple[float, float],
    px_m: float,
    shape: tuple[int, int],
    z_m: float,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Maps that resample a frame onto the plane z = ``z_m`` (columns east, rows south),
    ``px_m`` per pixel, the top-left pixel at ``corner_xy``."""

    def to_px(cr: Array) -> Array:
        x = corner_xy[0] + cr[:, 0] * px_m
        y = corner_xy[1] - cr[:, 1] * px_m
        return project(pose, intrinsics, np.column_stack([x, y, np.full(len(x), z_m)]))

    return smooth_maps(to_px, shape)
