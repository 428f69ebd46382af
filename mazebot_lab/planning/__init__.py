"""Planning: the paper's planner interface, built-in planners, student routines, Table 1."""

from mazebot_lab.planning.actions import (
    actions_to_cells,
    heading_after,
    heading_towards,
    path_to_actions,
)
from mazebot_lab.planning.adjacency import Adjacency, PlanFn, build_adjacency
from mazebot_lab.planning.builtin import bfs, dijkstra, make_astar
from mazebot_lab.planning.select import PLANNER_NAMES, get_planner
from mazebot_lab.planning.student import load_entry
from mazebot_lab.planning.validate import call_planner, check_reachable, validate_plan
from mazebot_lab.robot.actions import Action

__all__ = [
    "PLANNER_NAMES",
    "Action",
    "Adjacency",
    "PlanFn",
    "actions_to_cells",
    "bfs",
    "build_adjacency",
    "call_planner",
    "check_reachable",
    "dijkstra",
    "get_planner",
    "heading_after",
    "heading_towards",
    "load_entry",
    "make_astar",
    "path_to_actions",
    "validate_plan",
]
