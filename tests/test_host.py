"""The host: task defaults, the plan server's answers, the simulated link."""

from __future__ import annotations

from pathlib import Path

from mazebot_lab.config.schema import PlannerConfig, TargetChange
from mazebot_lab.geometry import Heading, Pose, cell_centre_m
from mazebot_lab.host.plan_server import PlanServer
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.link.messages import NoChange, Plan, PlanRequest
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning.actions import actions_to_cells


def open_maze() -> Maze:
    return Maze.empty(4, 4, name="open4")


def server(target: tuple[int, int] = (3, 0), **kw: object) -> PlanServer:
    planner = RoutePlanner(open_maze(), PlannerConfig(name="bfs"), Path("."))
    return PlanServer(planner, target, **kw)  # type: ignore[arg-type]


def seen_at(cell: tuple[int, int], heading: Heading) -> Pose:
    x, y = cell_centre_m(cell)
    return Pose(x + 0.01, y - 0.01, heading.theta_rad + 0.05)


def test_first_plan_is_the_shortest_path_as_actions() -> None:
    s = server()
    plan = s.first_plan((0, 0), Heading.E)
    assert plan.plan_id == 0
    assert plan.actions == (0, 0, 0, 4)
    assert actions_to_cells(plan.actions, (0, 0), Heading.E) == [(0, 0), (1, 0), (2, 0), (3, 0)]


def test_robot_where_the_plan_expects_gets_no_change() -> None:
    s = server()
    s.first_plan((0, 0), Heading.E)
    answer = s.answer(PlanRequest(0, 1), seen_at((1, 0), Heading.E))
    assert answer == NoChange(0)
    assert s.replans == 0


def test_robot_elsewhere_gets_a_new_plan_from_the_camera_cell() -> None:
    s = server()
    s.first_plan((0, 0), Heading.E)
    # the camera sees it one cell north, heading north: the plan starts there
    answer = s.answer(PlanRequest(0, 1), seen_at((0, 1), Heading.N))
    assert isinstance(answer, Plan) and answer.plan_id == 1
    cells = actions_to_cells(answer.actions, (0, 1), Heading.N)
    assert cells[0] == (0, 1) and cells[-1] == (3, 0)
    assert len(cells) == 5  # 4 steps: the shortest path from (0, 1)
    assert s.replans == 1 and "plan expects" in s.current.reason


def test_a_target_change_replans_at_the_next_request() -> None:
    s = server(target_changes=[TargetChange(target=[0, 3], time_s=1.0)])
    s.first_plan((0, 0), Heading.E)
    s.update_target(0.5, (0, 0))
    assert s.answer(PlanRequest(0, 1), seen_at((1, 0), Heading.E)) == NoChange(0)
    s.update_target(1.5, (1, 0))
    answer = s.answer(PlanRequest(0, 1), seen_at((1, 0), Heading.E))
    assert isinstance(answer, Plan)
    assert actions_to_cells(answer.actions, (1, 0), Heading.E)[-1] == (0, 3)
    assert "target changed" in s.current.reason


def test_a_target_change_by_cell() -> None:
    s = server(target_changes=[TargetChange(target=[0, 3], at_cell=[2, 0])])
    s.first_plan((0, 0), Heading.E)
    s.update_target(9.0, (1, 0))
    assert s.target == (3, 0)
    s.update_target(9.0, (2, 0))
    assert s.target == (0, 3)


def test_no_plan_possible_is_recorded_as_failure() -> None:
    s = server()
    s.first_plan((0, 0), Heading.E)
    off_the_maze = Pose(-0.5, -0.5, 0.0)
    assert s.answer(PlanRequest(0, 1), off_the_maze) is None
    assert s.failure is not None and "outside" in s.failure
