"""Running a planner routine safely and checking its output against the maze."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.sparse

from mazebot_lab.errors import InvalidPlanError, PlannerLoadError, RunInterrupted, TaskError
from mazebot_lab.geometry import Cell
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning.actions import heading_towards
from mazebot_lab.planning.adjacency import Adjacency, PlanFn
from mazebot_lab.planning.student import describe_exception, where_raised


def _read_only_copy(adjacency: Adjacency) -> Adjacency:
    """A copy the routine may not write to: its mistakes cannot change the maze."""
    if scipy.sparse.issparse(adjacency):
        copy: Any = adjacency.copy()  # scipy.sparse is untyped: issparse narrows nothing
        for array in (copy.data, copy.indices, copy.indptr):
            array.setflags(write=False)
        return copy
    dense = np.array(adjacency, copy=True)
    dense.setflags(write=False)
    return dense


def call_planner(plan: PlanFn, adjacency: Adjacency, start: int, target: int) -> object:
    """Run ``plan`` on a read-only copy of the adjacency; whatever it raises is an invalid plan
    (the reason names the file and line of the routine's code that raised, where known)."""
    try:
        return plan(_read_only_copy(adjacency), start, target)
    except (InvalidPlanError, PlannerLoadError, RunInterrupted):
        raise  # from a planner in a child process (process.py), or a signal: as they are
    except (Exception, SystemExit) as exc:  # SystemExit too: a student's exit() must not end a run
        raise InvalidPlanError(
            f"planner raised {describe_exception(exc)}{where_raised(exc)}"
        ) from exc


def _vertex(item: object, index: int) -> int:
    """One vertex index of a plan; whole floats pass (a plan computed in floating point)."""
    if isinstance(item, (int, np.integer)) and not isinstance(item, bool):  # True is no vertex
        return int(item)
    if isinstance(item, (float, np.floating)) and float(item).is_integer():
        return int(item)
    raise InvalidPlanError(f"vertex {index} is {item!r}, not a vertex index")


def plan_vertices(output: object) -> list[int]:
    """A routine's output as vertex indices; InvalidPlanError when it is no vertex sequence."""
    if isinstance(output, np.ndarray):
        if output.ndim != 1:
            raise InvalidPlanError(
                f"planner returned a {output.ndim}-D array of shape {output.shape}, "
                "expected a 1-D sequence of vertex indices"
            )
        items: Sequence[object] = output.tolist()
    elif isinstance(output, Sequence) and not isinstance(output, (str, bytes, bytearray)):
        items = output
    else:
        raise InvalidPlanError(
            f"planner returned {type(output).__name__} {_short_repr(output)}, "
            "expected a sequence of vertex indices"
        )
    try:
        listed = list(items)
    except Exception as exc:  # a home-made Sequence whose items cannot be read
        raise InvalidPlanError(f"reading the plan raised {describe_exception(exc)}") from exc
    return [_vertex(item, i) for i, item in enumerate(listed)]


def _short_repr(value: object, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def validate_plan(output: object, maze: Maze, start: Cell, target: Cell) -> list[Cell]:
    """The plan's cells, if it leads from start to target through open borders only.

    Raises InvalidPlanError naming the first fault (step k goes from cell k - 1 to cell k).
    """
    vertices = plan_vertices(output)
    if not vertices:
        raise InvalidPlanError("the plan is empty")
    n = maze.n_cells
    for i, v in enumerate(vertices):
        if not 0 <= v < n:
            raise InvalidPlanError(
                f"vertex {i} is {v}, outside 0..{n - 1} of the {maze.width}x{maze.height} maze"
            )
    cells = [maze.cell(v) for v in vertices]
    if cells[0] != start:
        raise InvalidPlanError(f"starts at {cells[0]}, expected the start {start}")
    if cells[-1] != target:
        raise InvalidPlanError(f"ends at {cells[-1]}, expected the target {target}")
    for k in range(1, len(cells)):
        a, b = cells[k - 1], cells[k]
        heading = heading_towards(a, b)
        if heading is None:
            raise InvalidPlanError(f"step {k}: {a} -> {b} is not between adjacent cells")
        if maze.wall(a, heading):
            raise InvalidPlanError(f"step {k}: {a} -> {b} crosses a partition")
    return cells


def check_reachable(maze: Maze, start: Cell, target: Cell) -> None:
    """Refuse a task whose target no plan can reach (a TaskError: bad input, not a bad plan)."""
    maze.check_cell(start, "start")
    maze.check_cell(target, "target")
    if maze.distances_from(start)[target[1], target[0]] < 0:
        raise TaskError(f"target {list(target)} is unreachable from start {list(start)}")
