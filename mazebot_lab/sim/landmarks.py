"""Magnetic sources under the maze floor: landmarks at the border midpoints, and clutter.

Every source is a magnetic dipole (position in the maze frame, metres, z up with the floor
at z = 0; moment in A m^2). A bar magnet is a row of dipoles along its length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import ClutterConfig, LandmarksConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M
from mazebot_lab.maze.model import Maze

FloatArray = npt.NDArray[np.float64]
ORIENTATIONS = ("vertical", "along_border", "across_border")
BORDER_SETS = ("all", "open")


@dataclass(frozen=True)
class Dipoles:
    """N dipoles: ``position_m`` (N, 3) in the maze frame, ``moment_Am2`` (N, 3)."""

    position_m: FloatArray
    moment_Am2: FloatArray

    def __len__(self) -> int:
        return len(self.position_m)

    @staticmethod
    def concat(*parts: Dipoles) -> Dipoles:
        return Dipoles(
            np.concatenate([p.position_m for p in parts]).reshape(-1, 3),
            np.concatenate([p.moment_Am2 for p in parts]).reshape(-1, 3),
        )


def landmark_dipoles(maze: Maze, cfg: LandmarksConfig) -> Dipoles:
    """One landmark under the middle of every cell border (or every open one).

    ``vertical``: north pole up (a disc on its face, or a block magnetised through its
    thickness); ``along_border`` / ``across_border``: horizontal, parallel / square to the
    border.
    """
    if cfg.orientation not in ORIENTATIONS:
        raise ConfigError(f"landmarks.orientation={cfg.orientation!r} is not one of {ORIENTATIONS}")
    if cfg.borders not in BORDER_SETS:
        raise ConfigError(f"landmarks.borders={cfg.borders!r} is not one of {BORDER_SETS}")
    if cfg.segments < 1:
        raise ConfigError(f"landmarks.segments={cfg.segments} must be at least 1")
    if not 0.0 <= cfg.length_m < CELL_M:
        raise ConfigError(f"landmarks.length_m={cfg.length_m} must be in [0, {CELL_M})")
    borders = [b for b in maze.borders() if cfg.borders == "all" or not b.wall]
    if not borders:
        return Dipoles(np.zeros((0, 3)), np.zeros((0, 3)))
    mid = np.array([b.midpoint_m for b in borders], dtype=float)
    # The unit vector along each border: east-west borders run along x.
    along = np.array([(1.0, 0.0) if b.horizontal else (0.0, 1.0) for b in borders])
    k = cfg.segments
    # Segment centres spread evenly over the bar's length.
    offsets = (np.arange(k) + 0.5) / k * cfg.length_m - cfg.length_m / 2
    xy = mid[:, None, :] + offsets[None, :, None] * along[:, None, :]  # (B, k, 2)
    position = np.concatenate([xy, np.full((len(borders), k, 1), -cfg.depth_m)], axis=2)
    if cfg.orientation == "vertical":
        direction = np.tile([0.0, 0.0, 1.0], (len(borders), 1))
    elif cfg.orientation == "along_border":
        direction = np.concatenate([along, np.zeros((len(borders), 1))], axis=1)
    else:
        across = along[:, ::-1]
        direction = np.concatenate([across, np.zeros((len(borders), 1))], axis=1)
    moment = np.repeat(direction[:, None, :] * (cfg.moment_Am2 / k), k, axis=1)
    return Dipoles(position.reshape(-1, 3), moment.reshape(-1, 3))


def clutter_dipoles(maze: Maze, cfg: ClutterConfig, rng: np.random.Generator) -> Dipoles:
    """Weak, mostly vertical sources at random places (drawn once): screws, metal fittings."""
    n = int(rng.poisson(max(cfg.sources_per_cell, 0.0) * maze.n_cells))
    if n == 0 or cfg.moment_Am2 == 0.0:
        return Dipoles(np.zeros((0, 3)), np.zeros((0, 3)))
    x = rng.uniform(0.0, maze.width * CELL_M, n)
    y = rng.uniform(0.0, maze.height * CELL_M, n)
    position = np.stack([x, y, np.full(n, -cfg.depth_m)], axis=1)
    tilt = np.abs(cfg.tilt_rad * rng.standard_normal(n))
    azimuth = rng.uniform(0.0, 2.0 * np.pi, n)
    up = rng.choice([-1.0, 1.0], n)
    magnitude = cfg.moment_Am2 * rng.uniform(0.5, 1.0, n)
    moment = magnitude[:, None] * np.stack(
        [np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), up * np.cos(tilt)], axis=1
    )
    return Dipoles(position, moment)


def maze_dipoles(maze: Maze, cfg: LandmarksConfig, rng: np.random.Generator) -> Dipoles:
    """The landmarks and the clutter together."""
    return Dipoles.concat(landmark_dipoles(maze, cfg), clutter_dipoles(maze, cfg.clutter, rng))
