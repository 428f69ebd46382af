"""The room's light on the floor plane: lamps with a gradient, a sunlit patch, a glare spot.

``gain`` multiplies a surface's shade (1 = the lamps' light at the maze's centre);
``glare`` is added (the lamp's specular spot on a glossy floor, in the same units).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import CameraSceneConfig

Array = npt.NDArray[np.float64]


def _smoothstep(x: Array) -> Array:
    t = np.clip(x, 0.0, 1.0)
    return np.asarray(t * t * (3 - 2 * t), dtype=np.float64)


def light_on_floor(
    xy_m: Array, scene: CameraSceneConfig, maze_size_m: tuple[float, float]
) -> tuple[Array, Array]:
    """(gain, glare) at floor points (N, 2)."""
    x, y = xy_m[:, 0], xy_m[:, 1]
    cx, cy = maze_size_m[0] / 2, maze_size_m[1] / 2
    span = max(maze_size_m)
    d = (math.cos(scene.gradient_azimuth_rad), math.sin(scene.gradient_azimuth_rad))
    along = ((x - cx) * d[0] + (y - cy) * d[1]) / span  # -0.5 .. 0.5 across the maze
    gain = 1.0 - scene.gradient * np.clip(along, -0.75, 0.75)
    if scene.sun_gain > 0:
        c, s = math.cos(scene.sun_angle_rad), math.sin(scene.sun_angle_rad)
        u = (x - scene.sun_x_m) * c + (y - scene.sun_y_m) * s
        v = -(x - scene.sun_x_m) * s + (y - scene.sun_y_m) * c
        edge = max(scene.sun_edge_m, 1e-4)
        inside_u = (scene.sun_size_m[0] / 2 - np.abs(u)) / edge + 0.5
        inside_v = (scene.sun_size_m[1] / 2 - np.abs(v)) / edge + 0.5
        gain = gain + scene.sun_gain * _smoothstep(inside_u) * _smoothstep(inside_v)
    r2 = (x - scene.glare_x_m) ** 2 + (y - scene.glare_y_m) ** 2
    glare = scene.glare_gain * np.exp(-r2 / (2 * scene.glare_radius_m**2))
    return np.asarray(gain, dtype=np.float64), np.asarray(glare, dtype=np.float64)
