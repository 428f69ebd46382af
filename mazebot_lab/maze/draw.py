"""Drawing a maze and a path on matplotlib axes, in metres in the maze frame.

This module is the matplotlib adapter: nothing else in the package imports matplotlib when
it is imported, so the simulator and the runner work without a plotting backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.patches import Rectangle

from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, Cell, cell_centre_m
from mazebot_lab.maze.model import Maze

PARTITION_COLOUR = "#8a8a8a"  # the kit's partitions are white: grey so they show on white paper
PARTITION_EDGE = "#5a5a5a"
POST_COLOUR = "#1f5fa8"  # bare aluminium posts, set apart from the partitions
MARGIN_M = 0.02


def _partitions(maze: Maze) -> list[Rectangle]:
    """A rectangle between the two posts of every partition."""
    length_m = CELL_M - POST_M
    half_t = PARTITION_THICKNESS_M / 2
    rects = []
    for j, i in zip(*maze.h_walls.nonzero(), strict=True):
        rects.append(
            Rectangle((i * CELL_M + POST_M / 2, j * CELL_M - half_t), length_m, 2 * half_t)
        )
    for y, i in zip(*maze.v_walls.nonzero(), strict=True):
        rects.append(
            Rectangle((i * CELL_M - half_t, y * CELL_M + POST_M / 2), 2 * half_t, length_m)
        )
    return rects


def draw_maze(ax: Axes, maze: Maze) -> None:
    """Partitions as 12 mm thick rectangles between posts, posts as 12 mm squares."""
    ax.add_collection(
        PatchCollection(
            _partitions(maze),
            facecolor=PARTITION_COLOUR,
            edgecolor=PARTITION_EDGE,
            linewidth=0.3,
            zorder=1,
        )
    )
    posts = [
        Rectangle((x_m - POST_M / 2, y_m - POST_M / 2), POST_M, POST_M)
        for x_m, y_m in maze.posts_m()
    ]
    ax.add_collection(PatchCollection(posts, facecolor=POST_COLOUR, edgecolor="none", zorder=2))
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
