"""run(cfg) -> Summary: load the maze, resolve the task, plan, convert, and drive (or not)."""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from pathlib import Path

from mazebot_lab.config.build import config_errors, one_line
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import BadInputError, InvalidPlanError
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import resolve_task
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.render import render_text
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.summary import Summary


def run(cfg: RunConfig, run_dir: Path, base_dir: Path) -> Summary:
    """Carry out one run and write its summary.json into run_dir. Bad input raises."""
    wall_start = time.perf_counter()
    maze = load_maze(cfg.maze, base_dir)
    ControlTables.from_config(cfg.controller)  # inconsistent tables fail before anything runs
    task = resolve_task(maze, cfg.maze, cfg.task)
    planner = RoutePlanner(maze, cfg.planner, base_dir)
    summary = Summary(
        outcome="planned",
        start=list(task.start),
        heading=task.heading.name,
        target=list(task.target),
        maze=maze.name,
        seed=cfg.seed,
        planner=cfg.planner.name,
        backend=cfg.backend.name,
        shortest_path_cells=maze.shortest_path_length(task.start, task.target),
    )
    try:
        route = planner.plan(task.start, task.heading, task.target)
    except InvalidPlanError as exc:
        summary.outcome = "invalid_plan"
        summary.reason = str(exc)
        print(render_text(maze, start=task.start, heading=task.heading, target=task.target))
    else:
        summary.planned_cells = [list(c) for c in route.cells]
        summary.actions = route.actions
        print(
            render_text(
                maze, path=route.cells, start=task.start, heading=task.heading, target=task.target
            )
        )
        if not cfg.dry_run:
            raise BadInputError(
                f"backend {cfg.backend.name!r} cannot drive a run yet; use dry_run=true to plan"
            )
    summary.wall_time_s = time.perf_counter() - wall_start
    summary.write(run_dir)
    return summary


def result_line(summary: Summary, run_dir: Path) -> str:
    if summary.outcome == "planned":
        codes = "".join(map(str, summary.actions))
        what = f"planned {len(summary.planned_cells)} cells, actions {codes}"
    elif summary.outcome == "invalid_plan":
        what = f"invalid plan: {summary.reason}"
    elif summary.outcome == "error":
        what = f"error: {summary.error}"
    else:
        what = (
            f"{summary.outcome} final cell {summary.final_cell} in {summary.sim_time_s:.1f} s sim, "
            f"{summary.collisions} collisions, {summary.replans} replans"
        )
    return f"{summary.maze or 'run'}: {what} -> {run_dir}"


BAD_INPUT: tuple[type[BaseException], ...] = (BadInputError, *config_errors())


def run_job(
    make_cfg: Callable[[], RunConfig], run_dir: Path, base_dir: Path, record_errors: bool
) -> Summary:
    """One job of the CLI. With record_errors (a sweep job), failures become a summary."""
    try:
        summary = run(make_cfg(), run_dir, base_dir)
    except BAD_INPUT as exc:
        if not record_errors:
            raise
        summary = Summary(outcome="error", error=one_line(exc))
        summary.write(run_dir)
    except Exception as exc:
        if not record_errors:
            raise
        (run_dir / "error.txt").write_text(traceback.format_exc())
        summary = Summary(outcome="error", error=f"internal {type(exc).__name__}: {exc}")
        summary.write(run_dir)
    print(result_line(summary, run_dir))
    return summary
