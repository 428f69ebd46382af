"""A target picked during a run (the console's click): the host replans at the robot's next
plan request, from the cell the robot is entering, and the log records the change."""

from __future__ import annotations

from pathlib import Path

from mazebot_lab.backends.sim import TickView
from mazebot_lab.config.schema import PlannerConfig
from mazebot_lab.console.__main__ import compose_config
from mazebot_lab.geometry import CELL_M, Cell, Heading, Pose
from mazebot_lab.host.plan_server import PlanServer
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.link.messages import Plan, PlanRequest
from mazebot_lab.logs.loader import load_log
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning.actions import actions_to_cells
from mazebot_lab.runner import run

ROOT = Path(__file__).resolve().parents[1]


def test_the_new_plan_starts_in_the_cell_being_entered() -> None:
    planner = RoutePlanner(Maze.empty(4, 4), PlannerConfig(name="bfs"), ROOT)
    server = PlanServer(planner, (3, 0), cell_tolerance_m=0.02)
    server.first_plan((0, 0), Heading.E)  # east along the south row
    server.change_target((0, 3))
    # The robot asks once half its body is in (1, 0); the camera still sees its centre 1 cm
    # short of the border, in (0, 0).
    answer = server.answer(PlanRequest(0, 1), Pose(CELL_M - 0.01, CELL_M / 2, 0.0))
    assert isinstance(answer, Plan)
    cells = actions_to_cells(answer.actions, (1, 0), Heading.E)
    assert cells[0] == (1, 0) and cells[-1] == (0, 3)
    assert server.current.route.cells == cells
    assert server.current.reason == "target changed to [0, 3]"


def test_a_target_picked_mid_run_is_reached_and_logged(tmp_path: Path) -> None:
    # lab1 from [0, 0] north towards [3, 3]; at 2.35 s the robot is entering [0, 2], where
    # the camera may still see it in [0, 1]. The new target [1, 0] is behind a partition.
    cfg = compose_config(["maze=lab1"])
    picked: Cell = (1, 0)
    seen: list[TickView] = []

    def observer(view: TickView) -> Cell | None:
        seen.append(view)
        return picked if len(seen) == 48 else None

    summary = run(cfg, tmp_path, ROOT, show_maze=False, observer=observer)
    assert (summary.outcome, summary.final_cell) == ("reached_target", [1, 0])
    assert summary.replans == 1 and summary.frames == len(seen)
    assert seen[46].target == (3, 3) and seen[48].target == picked
    assert seen[-1].plan.route.cells[-1] == picked
    events = load_log(tmp_path / "run.mcap")["/events"]
    changed = events[events["type"] == "target_changed"]
    assert list(changed["detail"]) == ["[1, 0]"] and list(changed.index) == [2.35]
    assert "target changed to [1, 0]" in list(events["detail"])


def test_watching_a_run_does_not_change_it(tmp_path: Path) -> None:
    cfg = compose_config(["maze=lab1", "seed=3"])
    watched = run(cfg, tmp_path / "watched", ROOT, show_maze=False, observer=lambda view: None)
    plain = run(cfg, tmp_path / "plain", ROOT, show_maze=False)
    assert (watched.outcome, watched.frames, watched.sim_time_s) == (
        plain.outcome,
        plain.frames,
        plain.sim_time_s,
    )
    logs = [load_log(tmp_path / name / "run.mcap") for name in ("watched", "plain")]
    for topic in ("/truth/pose", "/sensors/reflectance", "/events"):
        assert logs[0][topic].equals(logs[1][topic]), topic
