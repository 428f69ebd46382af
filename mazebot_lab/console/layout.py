"""What the page draws before any run: the maze, the task, Table 4's bins, the planners."""

from __future__ import annotations

from typing import Any

from mazebot_lab.config.schema import ControllerConfig
from mazebot_lab.geometry import CELL_M, Cell, Heading
from mazebot_lab.maze.model import Maze


def maze_layout(maze: Maze) -> dict[str, Any]:
    """The maze as the page draws it: ``h_walls[j][x]`` the border at y = j under cell (x, j),
    ``v_walls[y][i]`` the border at x = i left of cell (i, y) (as in ``Maze``)."""
    return {
        "name": maze.name,
        "width": maze.width,
        "height": maze.height,
        "cell_m": CELL_M,
        "h_walls": maze.h_walls.astype(bool).tolist(),
        "v_walls": maze.v_walls.astype(bool).tolist(),
    }


def sensor_layout(controller: ControllerConfig) -> dict[str, Any]:
    """Table 4 (rows tdL bins, columns tdR bins, in us) and the thresholds the readings meet."""
    linear = controller.linear
    return {
        "td_left_bins_us": linear.td_left_bins_us,
        "td_right_bins_us": linear.td_right_bins_us,
        "table": linear.table,
        "front_stop_us": controller.front_stop_us,
        "border_y_uT": controller.border.y_threshold_uT,
        "loop_rate_hz": controller.loop_rate_hz,
    }


def task_layout(start: Cell, heading: Heading, target: Cell) -> dict[str, Any]:
    return {"start": list(start), "heading": heading.name, "target": list(target)}
