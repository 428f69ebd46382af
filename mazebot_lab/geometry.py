"""Cells, headings and the maze frame (DESIGN section 3).

Cell (x, y): origin at the south-west corner, x east, y north; vertex v = y * width + x.
Maze frame: metres, origin at the centre of the south-west post; theta counter-clockwise
from +x (east = 0, north = pi/2).
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

CELL_M = 0.184  # cell pitch: partition length 170 mm + post 12 mm + fitting play
POST_M = 0.012  # posts are 12 x 12 mm
# Assumed: the paper gives no thickness, but its partitions slide into a track on each side
# of a 12 mm post (section 2.2), so they are thinner than the post: 6 mm leaves 3 mm of
# aluminium each side of the track, and a 178 mm corridor between partition faces. The nominal
# of maze.partition_thickness_m (its range: conf/assumptions/paper.yaml).
PARTITION_THICKNESS_M = 0.006
WALL_HEIGHT_M = 0.100

Cell = tuple[int, int]


class Heading(IntEnum):
    """Compass headings, clockwise from north."""

    N = 0
    E = 1
    S = 2
    W = 3

    @property
    def dx(self) -> int:
        return (0, 1, 0, -1)[self]

    @property
    def dy(self) -> int:
        return (1, 0, -1, 0)[self]

    @property
    def theta_rad(self) -> float:
        """The maze-frame angle of this heading (east = 0, north = pi/2)."""
        return (math.pi / 2, 0.0, -math.pi / 2, math.pi)[self]

    def turned(self, quarter_turns_clockwise: int) -> Heading:
        return Heading((self + quarter_turns_clockwise) % 4)

    @classmethod
    def parse(cls, text: str) -> Heading:
        try:
            return cls[text.strip().upper()]
        except KeyError:
            raise ValueError(f"heading {text!r} is not one of N, E, S, W") from None

    @classmethod
    def nearest(cls, theta_rad: float) -> Heading:
        """The heading closest to a maze-frame angle."""
        quarter = round(theta_rad / (math.pi / 2)) % 4  # 0 = E, 1 = N, 2 = W, 3 = S
        return (cls.E, cls.N, cls.W, cls.S)[quarter]


def step(cell: Cell, heading: Heading) -> Cell:
    return (cell[0] + heading.dx, cell[1] + heading.dy)


def cell_centre_m(cell: Cell) -> tuple[float, float]:
    return ((cell[0] + 0.5) * CELL_M, (cell[1] + 0.5) * CELL_M)


def nearest_cell(x_m: float, y_m: float) -> Cell:
    """The cell whose centre is nearest to a point (the paper's pose-to-vertex mapping)."""
    return (math.floor(x_m / CELL_M), math.floor(y_m / CELL_M))


class Pose(NamedTuple):
    """A planar pose in the maze frame: metres and radians (theta ccw from +x)."""

    x_m: float
    y_m: float
    theta_rad: float
