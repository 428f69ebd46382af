"""The maze as text, with a planned path, the robot's start and heading, and the target."""

from __future__ import annotations

from collections.abc import Sequence

from mazebot_lab.geometry import Cell, Heading
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.text_format import text_grid

HEADING_ARROWS = {Heading.N: "^", Heading.E: ">", Heading.S: "v", Heading.W: "<"}
PATH_MARK = "*"
TARGET_MARK = "T"
START_MARK = "S"  # when the heading is not known
GOAL_MARK = "G"


def render_text(
    maze: Maze,
    path: Sequence[Cell] = (),
    start: Cell | None = None,
    heading: Heading | None = None,
    target: Cell | None = None,
) -> str:
    """The maze in the text format: ``G`` goals, ``*`` path cells, ``T`` the target, and the
    start as an arrow of its heading (``^ > v <``), or ``S`` without one.

    Later marks win: a start on the path shows its arrow, a target on the path shows ``T``.
    A legend line under the drawing explains the marks it uses (north is up).
    """
    marks: dict[Cell, str] = {goal: GOAL_MARK for goal in maze.goals}
    # Cells may arrive as [x, y] lists (from a config or a log): key them as tuples.
    marks.update({(cell[0], cell[1]): PATH_MARK for cell in path})
    if target is not None:
        marks[(target[0], target[1])] = TARGET_MARK
    if start is not None:
        marks[(start[0], start[1])] = HEADING_ARROWS[heading] if heading is not None else START_MARK
    return text_grid(maze, marks) + "\n" + legend(set(marks.values()), heading)


def legend(used: set[str], heading: Heading | None) -> str:
    """``north up; > start facing E, * planned path, T target, o post, --- | partition``:
    the marks the drawing uses, then the kit's."""
    meanings = {PATH_MARK: "planned path", TARGET_MARK: "target", GOAL_MARK: "goal cell"}
    if heading is not None:
        meanings = {HEADING_ARROWS[heading]: f"start facing {heading.name}", **meanings}
    else:
        meanings = {START_MARK: "start", **meanings}
    shown = [f"{mark} {text}" for mark, text in meanings.items() if mark in used]
    return "north up; " + ", ".join([*shown, "o post", "--- | partition"])
