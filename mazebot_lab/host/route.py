"""From (maze, task, planner) to the checked vertex path and its Table 1 action codes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mazebot_lab.config.schema import PlannerConfig
from mazebot_lab.geometry import Cell, Heading
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning.actions import path_to_actions
from mazebot_lab.planning.adjacency import build_adjacency
from mazebot_lab.planning.select import get_planner
from mazebot_lab.planning.validate import call_planner, check_reachable, validate_plan


@dataclass(frozen=True)
class Route:
    cells: list[Cell]
    actions: list[int]


class RoutePlanner:
    """The host's planning step: built once per run, called for the first plan and each replan."""

    def __init__(
        self, maze: Maze, cfg: PlannerConfig, base_dir: Path, output_dir: Path | None = None
    ) -> None:
        self.maze = maze
        self.adjacency = build_adjacency(maze, cfg.sparse, cfg.max_dense_vertices)
        self.plan_fn = get_planner(cfg, maze.width, base_dir, output_dir)

    def plan(self, start: Cell, heading: Heading, target: Cell) -> Route:
        """Raises TaskError when the target is unreachable, InvalidPlanError for a bad plan."""
        check_reachable(self.maze, start, target)
        output = call_planner(
            self.plan_fn, self.adjacency, self.maze.vertex(start), self.maze.vertex(target)
        )
        cells = validate_plan(output, self.maze, start, target)
        return Route(cells=cells, actions=path_to_actions(cells, heading))
