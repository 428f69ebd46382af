"""Drawing a maze and a path on matplotlib axes, in metres in the maze frame.

This module is the matplotlib adapter: nothing else in the package imports matplotlib when
it is imported, so the simulator and the runner work without a plotting backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection

from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, Cell, cell_centre_m
from mazebot_lab.maze.model import Maze

PARTITION_COLOUR = "#8a8a8a"  # the kit's partitions are white: grey so they show on white paper
PARTITION_EDGE = "#5a5a5a"
POST_COLOUR = "#1f5fa8"  # bare aluminium posts, set apart from the partitions
MARGIN_M = 0.02
FloatArray = npt.NDArray[np.float64]


def _boxes(x0_m: npt.ArrayLike, y0_m: npt.ArrayLike, w_m: float, h_m: float) -> FloatArray:
    """Rectangles from their lower left corners and size, as (N, 4, 2) vertices."""
    x0, y0 = np.asarray(x0_m, dtype=float), np.asarray(y0_m, dtype=float)
    xs = np.stack([x0, x0 + w_m, x0 + w_m, x0], axis=1)
    ys = np.stack([y0, y0, y0 + h_m, y0 + h_m], axis=1)
    return np.stack([xs, ys], axis=2).reshape(-1, 4, 2)


def _partitions(maze: Maze) -> FloatArray:
    """A rectangle between the two posts of every partition, as (N, 4, 2) vertices."""
    length_m = CELL_M - POST_M
    half_t = PARTITION_THICKNESS_M / 2
    j, i = maze.h_walls.nonzero()
    across = _boxes(i * CELL_M + POST_M / 2, j * CELL_M - half_t, length_m, 2 * half_t)
    y, i = maze.v_walls.nonzero()
    along = _boxes(i * CELL_M - half_t, y * CELL_M + POST_M / 2, 2 * half_t, length_m)
    return np.concatenate([across, along])


def draw_maze(ax: Axes, maze: Maze) -> None:
    """Partitions as 12 mm thick rectangles between posts, posts as 12 mm squares (one
    collection of polygons each: a patch a wall costs ten times as much to draw)."""
    ax.add_collection(
        PolyCollection(
            list(_partitions(maze)),
            facecolor=PARTITION_COLOUR,
            edgecolor=PARTITION_EDGE,
            linewidth=0.3,
            zorder=1,
        )
    )
    posts = np.asarray(maze.posts_m(), dtype=float).reshape(-1, 2) - POST_M / 2
    ax.add_collection(
        PolyCollection(
            list(_boxes(posts[:, 0], posts[:, 1], POST_M, POST_M)),
            facecolor=POST_COLOUR,
            edgecolor="none",
            zorder=2,
        )
    )
    ax.set_xlim(-MARGIN_M, maze.width * CELL_M + MARGIN_M)
    ax.set_ylim(-MARGIN_M, maze.height * CELL_M + MARGIN_M)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_path(ax: Axes, cells: Sequence[Cell], **style: Any) -> None:
    """A line through the centres of ``cells``; ``style`` goes to ``Axes.plot``."""
    centres = [cell_centre_m((cell[0], cell[1])) for cell in cells]
    if not centres:
        return
    xs_m, ys_m = zip(*centres, strict=True)
    defaults: dict[str, Any] = {"color": "tab:red", "marker": "o", "markersize": 3}
    ax.plot(xs_m, ys_m, **(defaults | style))
