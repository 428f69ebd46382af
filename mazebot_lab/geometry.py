"""Cells, headings and the maze frame (DESIGN section 3).

Cell (x, y): origin at the south-west corner, x east, y north; vertex v = y * width + x.
Maze frame: metres, origin at the centre of the south-west post; theta counter-clockwise
from +x (east = 0, north = pi/2).
"""

from __future__ import annotations

import math
from enum import IntEnum
from importlib import resources
from typing import NamedTuple

import yaml

CELL_M = 0.184  # cell pitch: partition length 170 mm + post 12 mm + fitting play
POST_M = 0.012  # posts are 12 x 12 mm


def _kit_nominal(key: str) -> float:
    """A value of the kit as conf/maze/kit/paper.yaml gives it: the one source of the value,
    composed into every maze's config and read here for what draws the nominal kit."""
    text = resources.files("mazebot_lab.conf").joinpath("maze/kit/paper.yaml").read_text()
    return float(yaml.safe_load(text)[key])


# The partitions' nominal thickness (maze.partition_thickness_m is the run's value).
PARTITION_THICKNESS_M = _kit_nominal("partition_thickness_m")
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
