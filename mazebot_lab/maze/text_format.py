"""The micromouse text format (.txt, .map): posts, partitions and cell marks drawn in ASCII.

Each cell is 4 characters wide and 2 lines tall. Post lines (``o`` or ``+`` at every
corner, ``---`` for a horizontal partition) alternate with wall lines (``|`` for a vertical
partition, the cell's 3 characters in between). The first line is the north edge, so cell
(0, 0) is the south-west one. An ``S`` in a cell marks the start, a ``G`` a goal cell.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from mazebot_lab.errors import MazeFormatError
from mazebot_lab.geometry import Cell
from mazebot_lab.maze.model import Maze

POSTS = "o+"
CELL_CHARS = 3  # the characters between two posts or two vertical walls
PITCH = CELL_CHARS + 1


def _error(name: str, line_no: int, col: int, message: str) -> MazeFormatError:
    """An error at a 1-based line and column of the text."""
    return MazeFormatError(f"maze {name!r}, line {line_no}, column {col}: {message}")


def parse_text(text: str, name: str = "unnamed") -> Maze:
    """Read a maze in the micromouse text format; the size is read from the text."""
    raw = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    numbered = [(i + 1, line.rstrip()) for i, line in enumerate(raw)]
    # Blank lines around the drawing are layout, not maze (a YAML block ends with one).
    while numbered and not numbered[-1][1]:
        numbered.pop()
    while numbered and not numbered[0][1]:
        numbered.pop(0)
    if not numbered:
        raise MazeFormatError(f"maze {name!r}: the text is empty, expected a maze drawing")

    first_no, first = numbered[0]
    if (len(first) - 1) % PITCH != 0 or len(first) < PITCH + 1:
        raise _error(
            name,
            first_no,
            len(first),
            f"the north edge is {len(first)} characters long, expected 4 * width + 1 "
            "(a post every 4 characters)",
        )
    width = (len(first) - 1) // PITCH
    if len(numbered) % 2 == 0:
        last_no = numbered[-1][0]
        raise _error(
            name,
            last_no + 1,
            1,
            f"the drawing has {len(numbered)} lines, expected an odd number "
            "(a post line, then a wall line and a post line per row); the south edge is missing",
        )
    height = (len(numbered) - 1) // 2
    if height == 0:
        raise _error(
            name, first_no + 1, 1, "expected a wall line and a south edge under the north edge"
        )
    full = PITCH * width + 1

    h_walls = np.zeros((height + 1, width), dtype=bool)
    v_walls = np.zeros((height, width + 1), dtype=bool)
    start: Cell | None = None
    goals: list[Cell] = []

    for row, (line_no, line) in enumerate(numbered):
        if len(line) > full:
            raise _error(
                name,
                line_no,
                full + 1,
                f"line is {len(line)} characters long, expected at most {full} "
                f"for a maze {width} cells wide (set by line {first_no})",
            )
        padded = line.ljust(full)
        if row % 2 == 0:
            j = height - row // 2  # border index from the south
            for i in range(width + 1):
                col = PITCH * i
                if padded[col] not in POSTS:
                    raise _error(
                        name, line_no, col + 1, f"expected a post 'o', found {padded[col]!r}"
                    )
                if i == width:
                    break
                seg = padded[col + 1 : col + PITCH]
                if seg == "-" * CELL_CHARS:
                    h_walls[j, i] = True
                elif seg != " " * CELL_CHARS:
                    raise _error(
                        name,
                        line_no,
                        col + 2,
                        f"expected a horizontal wall '---' or an opening '   ', found {seg!r}",
                    )
        else:
            y = height - 1 - row // 2
            for i in range(width + 1):
                col = PITCH * i
                if padded[col] == "|":
                    v_walls[y, i] = True
                elif padded[col] != " ":
                    raise _error(
                        name,
                        line_no,
                        col + 1,
                        f"expected a vertical wall '|' or an opening ' ', found {padded[col]!r}",
                    )
                if i == width:
                    break
                for k, ch in enumerate(padded[col + 1 : col + PITCH]):
                    if ch == "S":
                        if start is not None and start != (i, y):
                            raise _error(
                                name,
                                line_no,
                                col + 2 + k,
                                f"a second start 'S' in cell ({i}, {y}); the first is in "
                                f"cell ({start[0]}, {start[1]})",
                            )
                        start = (i, y)
                    elif ch == "G":
                        if (i, y) not in goals:
                            goals.append((i, y))
                    elif ch != " ":
                        raise _error(
                            name,
                            line_no,
                            col + 2 + k,
                            f"expected ' ', 'S' or 'G' inside cell ({i}, {y}), found {ch!r}",
                        )
    goals.sort(key=lambda c: (c[1], c[0]))
    return Maze(width, height, h_walls, v_walls, name=name, start=start, goals=tuple(goals))


def text_grid(maze: Maze, marks: Mapping[Cell, str]) -> str:
    """The maze drawn in the text format, ``marks[cell]`` (up to 3 characters) centred in cells."""
    lines: list[str] = []
    for j in range(maze.height, -1, -1):
        posts = "".join("o" + ("---" if maze.h_walls[j, i] else "   ") for i in range(maze.width))
        lines.append(posts + "o")
        if j == 0:
            break
        y = j - 1
        row = []
        for i in range(maze.width):
            mark = marks.get((i, y), "")
            if len(mark) > CELL_CHARS:
                raise ValueError(f"cell mark {mark!r} is longer than {CELL_CHARS} characters")
            row.append(("|" if maze.v_walls[y, i] else " ") + mark.center(CELL_CHARS))
        row.append("|" if maze.v_walls[y, maze.width] else " ")
        lines.append("".join(row).rstrip())
    return "\n".join(lines) + "\n"


def write_text(maze: Maze) -> str:
    """The maze in the text format, with ``S`` on the start cell and ``G`` on each goal."""
    marks: dict[Cell, str] = {goal: "G" for goal in maze.goals}
    if maze.start is not None:
        marks[maze.start] = "S" + marks.get(maze.start, "")
    return text_grid(maze, marks)
