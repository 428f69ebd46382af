"""run(cfg) -> Summary: load the maze, resolve the task, plan, convert, and drive (or not)."""

from __future__ import annotations

import gc
import logging
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mazebot_lab.config.build import config_errors, one_line, to_yaml
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import BadInputError, InvalidPlanError, RunInterrupted
from mazebot_lab.firmware.select import controller_metadata
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task, resolve_task
from mazebot_lab.interruption import mark_interrupted
from mazebot_lab.logs.live import LiveServer
from mazebot_lab.logs.recorder import Recorder, epoch_ns, install_signal_close
from mazebot_lab.logs.topics import META_CONFIG, META_SEED
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.render import render_text
from mazebot_lab.report.crossings import (
    DetectionMatch,
    body_fraction_past_border,
    crossing_rows,
    match_detections,
)
from mazebot_lab.report.trajectory import plot_trajectory
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.summary import Summary

if TYPE_CHECKING:
    from mazebot_lab.backends.sim import DriveResult, Observer

log = logging.getLogger(__name__)


def run(
    cfg: RunConfig,
    run_dir: Path,
    base_dir: Path,
    show_maze: bool = True,
    observer: Observer | None = None,
) -> Summary:
    """Carry out one run and write its summary.json into run_dir. Bad input raises.

    ``show_maze`` prints the maze with the planned path (single runs; a sweep stays terse);
    ``observer`` watches each control tick of a simulated run (the lab console).
    """
    wall_start = time.perf_counter()
    if cfg.backend.name == "replay":  # the log holds the maze, the task and the plan
        summary = replay(cfg, run_dir)
        summary.wall_time_s = time.perf_counter() - wall_start
        summary.write(run_dir)
        return summary
    maze = load_maze(cfg.maze, base_dir, cfg.camera)
    tables = ControlTables.from_config(cfg.controller)  # bad tables fail before anything runs
    task = resolve_task(maze, cfg.maze, cfg.task)
    planner = RoutePlanner(maze, cfg.planner, base_dir, run_dir)
    summary = Summary(
        outcome="planned",
        start=list(task.start),
        heading=task.heading.name,
        target=list(task.target),
        maze=maze.name,
        seed=cfg.seed,
        planner=cfg.planner.name,
        backend=cfg.backend.name,
        controller=cfg.controller.name,
        implementation=cfg.controller.implementation,
        shortest_path_cells=maze.shortest_path_length(task.start, task.target),
    )
    log.debug(
        "%s: start %s facing %s, target %s, planner %s, backend %s, seed %d%s",
        maze.name, list(task.start), task.heading.name, list(task.target), cfg.planner.name,
        cfg.backend.name, cfg.seed, ", dry run" if cfg.dry_run else "",
    )  # fmt: skip
    try:
        route = planner.plan(task.start, task.heading, task.target)
    except InvalidPlanError as exc:
        summary.outcome = "invalid_plan"
        summary.reason = str(exc)
        if show_maze:
            print(render_text(maze, start=task.start, heading=task.heading, target=task.target))
    else:
        summary.planned_cells = [list(c) for c in route.cells]
        summary.actions = route.actions
        if show_maze:
            print(
                render_text(
                    maze,
                    path=route.cells,
                    start=task.start,
                    heading=task.heading,
                    target=task.target,
                )
            )
        if not cfg.dry_run:
            try:
                with heap_frozen():
                    drive(cfg, maze, task, planner, tables, summary, run_dir, observer)
            except RunInterrupted as stop:  # the log is closed: say how far it got, then stop
                log_path = run_dir / "run.mcap" if cfg.backend.record else None
                mark_interrupted(summary, stop.signum, log_path)
                summary.wall_time_s = time.perf_counter() - wall_start
                summary.write(run_dir)
                raise
    summary.wall_time_s = time.perf_counter() - wall_start
    summary.write(run_dir)
    return summary


@contextmanager
def heap_frozen() -> Iterator[None]:
    """The objects alive on entry (the modules, the config, the maze, ...) left out of the
    cyclic garbage collector's passes until the block ends (``gc.freeze``): a full pass
    over them costs tens of ms, and a run's objects are what come and go. On exit they
    are collectable again (``gc.unfreeze``), so the runs of a sweep in one process leave
    nothing behind."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def replay(cfg: RunConfig, run_dir: Path) -> Summary:
    """The recorded run, replayed through a controller built from the log's own config."""
    from mazebot_lab.backends.replay import replay_log
    from mazebot_lab.replay import describe, plot_replay

    if not cfg.backend.log:
        raise BadInputError("backend=replay needs the log to replay: backend.log=RUN.mcap")
    report = replay_log(cfg.backend.log)
    print(describe(report))
    task = report.recorded_task
    summary = Summary(
        outcome=report.recorded_outcome or "unknown",
        reached_target=report.recorded_outcome == "reached_target",
        sim_time_s=round(report.end_t_s, 6),
        frames=report.ticks,
        start=None if task.start is None else list(task.start),
        heading=None if task.heading is None else task.heading.name,
        target=None if task.target is None else list(task.target),
        final_cell=None if task.final_cell is None else list(task.final_cell),
        reason=None
        if report.recorded_outcome
        else "the log does not record how its run ended"
        + (" (it is truncated)" if report.truncated else ""),
        maze=report.config.maze.name,
        seed=report.config.seed,
        planner=report.config.planner.name,
        backend="replay",
    )
    summary.extra["replay"] = report.summary_dict()
    run_dir.mkdir(parents=True, exist_ok=True)
    plot_replay(report, run_dir / "trajectory.png")
    return summary


def drive(
    cfg: RunConfig,
    maze: Maze,
    task: Task,
    planner: RoutePlanner,
    tables: ControlTables,
    summary: Summary,
    run_dir: Path,
    observer: Observer | None = None,
) -> None:
    """Drive the planned run on the configured backend and fill in the summary."""
    if cfg.backend.name not in ("sim", "serial", "simavr"):
        raise BadInputError(
            f"backend={cfg.backend.name} cannot drive a run yet; backend=sim, "
            "backend=serial and backend=simavr can (or dry_run=true to plan only)"
        )
    if cfg.backend.name == "serial" and observer is not None:
        raise BadInputError("the lab console watches simulated runs: backend=sim")
    from mazebot_lab.backends.sim import drive_sim  # the physics stack, only when driving

    if cfg.backend.name == "simavr":
        from mazebot_lab.backends.simavr import drive_simavr as drive_sim

    rng = np.random.default_rng(cfg.seed)
    run_dir.mkdir(parents=True, exist_ok=True)
    recorder = live = None
    if cfg.live and not cfg.backend.record:
        raise BadInputError("live=true serves what is recorded: it needs backend.record=true")
    if cfg.backend.record:
        metadata = {META_CONFIG: to_yaml(cfg), META_SEED: str(cfg.seed)}
        metadata.update(controller_metadata(cfg.controller.implementation))
        epoch = epoch_ns(cfg.backend.log_epoch)
        if cfg.live:
            live = LiveServer(cfg.backend.live_port, cfg.backend.live_speed)
            log.info("live: %s (in Foxglove: Open connection, Foxglove WebSocket)", live.url)
        recorder = Recorder(
            run_dir / "run.mcap",
            metadata,
            epoch_ns=epoch,
            sink=live,
            compression=str(cfg.backend.log_compression),
        )
    try:
        with install_signal_close(recorder):
            if cfg.backend.name == "serial":
                from mazebot_lab.backends.serial import drive_serial

                run = drive_serial(maze, cfg, task, planner, tables, rng, recorder)
            else:
                result = drive_sim(maze, cfg, task, planner, tables, rng, recorder, observer)
    finally:
        if recorder is not None:
            recorder.close()
        if live is not None:
            live.close()
    if cfg.backend.name == "serial":
        from mazebot_lab.backends.serial import fill_summary

        fill_summary(summary, run, maze, task, run_dir, cfg.seed)
        return
    if cfg.backend.name == "simavr":  # the firmware's .elf ran the controller, on the AVR
        summary.implementation = "firmware"
        summary.extra["controller_on"] = "simavr atmega328p"
    summary.outcome = result.outcome
    summary.reached_target = result.outcome == "reached_target"
    summary.collisions = result.collisions
    summary.sim_time_s = round(result.sim_time_s, 6)
    summary.final_cell = list(result.final_cell)
    summary.replans = result.replans
    summary.frames = result.frames
    summary.reason = result.detail or None
    summary.extra["link_lost"] = result.link_lost
    summary.extra["link"] = result.link
    summary.border_detections = len(result.border_times_s)
    match = match_to_truth(cfg, result)
    summary.false_borders, summary.missed_borders = len(match.false_s), len(match.missed_s)
    summary.plan_requests = len(result.plan_requests)
    if result.plan_requests:
        length_m, width_m = cfg.robot.body_length_m, cfg.robot.body_width_m
        summary.plan_request_min_body_fraction = round(
            min(body_fraction_past_border(p, length_m, width_m) for p in result.plan_requests), 4
        )
    plot_trajectory(
        run_dir / "trajectory.png",
        maze,
        result.plans,
        result.trajectory,
        result.borders,
        result.collision_points,
        title=f"{maze.name}, seed {cfg.seed}",
        start=task.start,
        target=task.target,
        ended=f"ended: {result.outcome}" + (f" ({result.detail})" if result.detail else ""),
    )


def match_to_truth(cfg: RunConfig, result: DriveResult) -> DetectionMatch:
    """The run's border detections against its true crossings, as the run report matches
    them: the crossings of the point between the side sensors, from the true trajectory."""
    side_x_m = [m.x_m for m in cfg.robot.sensors if m.name.startswith("side_")]
    lead_m = float(np.mean(side_x_m)) if side_x_m else cfg.robot.body_length_m / 2
    pose = np.array([(p.x_m, p.y_m, p.theta_rad) for p in result.trajectory]).reshape(-1, 3)
    t_s = np.arange(len(pose)) / cfg.controller.loop_rate_hz
    crossings = crossing_rows(t_s, pose[:, 0], pose[:, 1], pose[:, 2], lead_m)
    return match_detections(result.border_times_s, [row[0] for row in crossings])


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
    make_cfg: Callable[[], RunConfig], run_dir: Path, base_dir: Path, in_sweep: bool
) -> Summary:
    """One job of the CLI. In a sweep, failures become the job's summary instead of raising."""
    try:
        summary = run(make_cfg(), run_dir, base_dir, show_maze=not in_sweep)
    except BAD_INPUT as exc:
        if not in_sweep:
            raise
        summary = Summary(outcome="error", error=one_line(exc))
        summary.write(run_dir)
    except Exception as exc:
        if not in_sweep:
            raise
        (run_dir / "error.txt").write_text(traceback.format_exc())
        summary = Summary(outcome="error", error=f"internal {type(exc).__name__}: {exc}")
        summary.write(run_dir)
    log.info(result_line(summary, run_dir))
    return summary
