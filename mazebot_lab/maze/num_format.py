"""The .num format: one line per cell, ``x y N E S W`` with wall flags 0 or 1, origin south-west."""

from __future__ import annotations

import numpy as np

from mazebot_lab.errors import MazeFormatError
from mazebot_lab.geometry import Heading
from mazebot_lab.maze.model import WALL_BITS, Maze

SIDES = (Heading.N, Heading.E, Heading.S, Heading.W)  # the column order of the flags


def parse_num(text: str, name: str = "unnamed") -> Maze:
    """Read a .num maze; the size is the largest x and y plus one, and every cell must appear once.

    A wall that its two cells describe differently raises MazeValidationError naming both.
    """
    rows: dict[tuple[int, int], tuple[int, int]] = {}  # cell -> (line number, wall bits)
    for line_no, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 6:
            raise MazeFormatError(
                f"maze {name!r}, line {line_no}: expected 6 fields 'x y N E S W', "
                f"found {len(fields)}: {line.strip()!r}"
            )
        try:
            x, y, *flags = (int(f) for f in fields)
        except ValueError:
            raise MazeFormatError(
                f"maze {name!r}, line {line_no}: expected integers 'x y N E S W', "
                f"found {line.strip()!r}"
            ) from None
        if x < 0 or y < 0:
            raise MazeFormatError(
                f"maze {name!r}, line {line_no}: cell ({x}, {y}) has a negative coordinate"
            )
        bits = 0
        for side, flag in zip(SIDES, flags, strict=True):
            if flag not in (0, 1):
                raise MazeFormatError(
                    f"maze {name!r}, line {line_no}: the {side.name} wall flag of cell "
                    f"({x}, {y}) is {flag}, expected 0 or 1"
                )
            bits |= WALL_BITS[side] * flag
        if (x, y) in rows:
            raise MazeFormatError(
                f"maze {name!r}, line {line_no}: cell ({x}, {y}) is listed again "
                f"(first on line {rows[(x, y)][0]})"
            )
        rows[(x, y)] = (line_no, bits)
    if not rows:
        raise MazeFormatError(f"maze {name!r}: no cells, expected lines 'x y N E S W'")

    width = 1 + max(x for x, _ in rows)
    height = 1 + max(y for _, y in rows)
    if len(rows) != width * height:
        # The first gap in row-major order lies within the first len(rows) + 1 cells, so this
        # stays short even when a stray line claims a huge maze.
        missing = next(
            (i % width, i // width)
            for i in range(len(rows) + 1)
            if (i % width, i // width) not in rows
        )
        raise MazeFormatError(
            f"maze {name!r}: cell ({missing[0]}, {missing[1]}) is missing from a "
            f"{width}x{height} maze"
        )
    grid = np.zeros((height, width), dtype=np.uint8)
    for (x, y), (_, bits) in rows.items():
        grid[y, x] = bits
    return Maze.from_cell_walls(grid, name=name)


def write_num(maze: Maze) -> str:
    """The maze as .num text, cells in x-major order (x, then y)."""
    bits = maze.cell_walls()
    lines = []
    for x in range(maze.width):
        for y in range(maze.height):
            flags = " ".join("1" if bits[y, x] & WALL_BITS[side] else "0" for side in SIDES)
            lines.append(f"{x} {y} {flags}")
    return "\n".join(lines) + "\n"
