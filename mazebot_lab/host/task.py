"""The task of a run: start cell, initial heading and target, from the config or the maze."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from mazebot_lab.config.schema import MazeConfig, TaskConfig
from mazebot_lab.errors import TaskError
from mazebot_lab.geometry import Cell, Heading
from mazebot_lab.maze.model import Maze


@dataclass(frozen=True)
class Task:
    start: Cell
    heading: Heading
    target: Cell


def resolve_task(maze: Maze, maze_cfg: MazeConfig, task: TaskConfig) -> Task:
    """task.* overrides the maze config's own; for files: S facing its open side, the G nearest
    the centre."""
    start = _cell(task.start, "task.start") or _cell(maze_cfg.start, "maze.start") or maze.start
    if start is None:
        start = (0, 0)
    maze.check_cell(start, "task.start")
    heading = task.heading if task.heading is not None else maze_cfg.heading
    if heading is None:
        heading = open_side(maze, start)
    target = _cell(task.target, "task.target") or _cell(maze_cfg.target, "maze.target")
    if target is None:
        target = goal_nearest_centre(maze)
    maze.check_cell(target, "task.target")
    return Task(start=start, heading=Heading(heading), target=target)


def open_side(maze: Maze, cell: Cell) -> Heading:
    for heading in Heading:  # N, E, S, W: a start cell usually opens to the north
        if not maze.wall(cell, heading):
            return heading
    raise TaskError(f"start cell {list(cell)} is walled in on all four sides")


def goal_nearest_centre(maze: Maze) -> Cell:
    if not maze.goals:
        raise TaskError(f"maze {maze.name!r} marks no goal cell (G); set task.target=[x,y]")
    cx, cy = (maze.width - 1) / 2, (maze.height - 1) / 2
    return min(maze.goals, key=lambda c: ((c[0] - cx) ** 2 + (c[1] - cy) ** 2, c[1], c[0]))


def _cell(value: Sequence[int] | None, key: str) -> Cell | None:
    if value is None:
        return None
    if len(value) != 2:
        raise TaskError(f"{key}={list(value)} is not a cell [x, y]")
    return (int(value[0]), int(value[1]))
