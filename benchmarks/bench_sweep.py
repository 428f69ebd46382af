"""A sweep of lab3 runs on this machine's cores (DESIGN section 6: 40 runs on 2 cores at
least 200 runs a minute, and at least 1.8x Hydra's basic launcher).

Runs ``python -m mazebot_lab -m maze=lab3 'seed=range(N)' hydra/launcher=L`` into a
temporary sweep directory for the basic launcher (one job after another, in the command's
own process), the joblib launcher (a worker per core) and the project's pool launcher (a
worker per core, forked from the sweep's process), with recording on (as a user's sweep
records), and times each from the command's start to its end: Hydra's start-up, the
workers, every run and the results table included. They alternate, the best of each
counts.

Then the fixed cost a job pays besides its run, measured in this process: composing its
config (Hydra's compose and the typed schema; and what a sweep's job pays, a copy of the
sweep's composition with its values applied), the set-up before the robot moves (maze,
task, plan: a dry run), opening and closing the log with its maze and metadata, and drawing
``trajectory.png`` (a process's first picture of the maze, on a new figure, and a later one,
on the figure kept with the maze drawn); and what a sweep command costs besides its jobs
(a one-job sweep's wall time less its job's). Prints a table and writes
benchmarks/results/sweep.json.
Usage: python benchmarks/bench_sweep.py [--runs 40] [--repeats 1]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode

from mazebot_lab.config.build import build_run_config, to_yaml
from mazebot_lab.config.store import register
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import META_CONFIG, META_SEED
from mazebot_lab.maze.load import load_maze
from mazebot_lab.report.trajectory import _KEPT as kept_figures
from mazebot_lab.report.trajectory import plot_trajectory
from mazebot_lab.runner import run
from mazebot_lab.sweep.compose_cache import SweepConfigs

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "sweep.json"
LAUNCHERS = ("basic", "joblib", "pool")


def sweep(runs: int, launcher: str, sweep_dir: Path) -> float:
    """Wall seconds of one lab3 sweep of ``runs`` seeds into ``sweep_dir``."""
    command = [
        sys.executable,
        "-m",
        "mazebot_lab",
        "-m",
        "maze=lab3",
        f"seed=range({runs})",
        f"hydra/launcher={launcher}",
        f"hydra.sweep.dir={sweep_dir}",
    ]
    begin = time.perf_counter()
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True, env=dict(os.environ))
    return time.perf_counter() - begin


def best_ms(job: Callable[[], Any], repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        begin = time.perf_counter()
        job()
        times.append(time.perf_counter() - begin)
    return round(1000.0 * min(times), 1)


def fixed_costs(tmp: Path) -> dict[str, float]:
    """Milliseconds of each fixed cost of a lab3 job, best of a few, in a warm process."""
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):

        def composed() -> Any:
            return build_run_config(compose("config", overrides=["maze=lab3", "seed=3"]))

        cfg = composed()
        compose_ms = best_ms(composed)
        # what a sweep job pays (mazebot_lab.sweep.compose_cache): a copy of the sweep's
        # composition with the job's values applied
        loader = GlobalHydra.instance().config_loader()
        master = loader.load_configuration(
            "config", overrides=[f"hydra.sweep.dir={tmp}/s"], run_mode=RunMode.MULTIRUN
        )
        cached = SweepConfigs(loader)
        seeds = iter(range(10**6))
        sweep_compose_ms = best_ms(
            lambda: cached.load_sweep_config(master, ["maze=lab3", f"seed={next(seeds)}"])
        )
    dry = build_run_config_dry(cfg)
    maze = load_maze(cfg.maze, ROOT)
    summary = run(cfg, tmp / "lab3", ROOT, show_maze=False)  # a whole run, for the picture
    setup_ms = best_ms(lambda: run(dry, tmp / "dry", ROOT, show_maze=False))

    def log() -> None:
        metadata = {META_CONFIG: to_yaml(cfg), META_SEED: str(cfg.seed)}
        with Recorder(tmp / "run.mcap", metadata) as recorder:
            recorder.write_maze(maze)
            recorder.write_robot_model((0.11, 0.094, 0.083))

    trajectory = [_pose(p) for p in np.linspace(0.0, 1.0, summary.frames)]

    def picture() -> None:
        plot_trajectory(
            tmp / "trajectory.png", maze, [[(0, 0), (0, 1)]], trajectory, trajectory[:5],
            title="lab3", start=(0, 0), target=(3, 3), ended="ended: reached_target",
        )  # fmt: skip

    def first_picture() -> None:  # a process's first picture of the maze: a new figure
        kept_figures.clear()
        picture()

    picture_ms = best_ms(picture)  # a later one: the figure with the maze kept
    return {
        "compose_ms": compose_ms,
        "sweep_compose_ms": sweep_compose_ms,
        "setup_dry_run_ms": setup_ms,
        "log_open_close_ms": best_ms(log),
        "trajectory_png_ms": picture_ms,
        "trajectory_png_first_ms": best_ms(first_picture),
        "lab3_run_wall_ms": round(1000.0 * summary.wall_time_s, 1),
    }


def build_run_config_dry(cfg: Any) -> Any:
    import dataclasses

    return dataclasses.replace(cfg, dry_run=True)


def _pose(s: float) -> Any:
    from mazebot_lab.geometry import Pose

    return Pose(0.092 + 0.5 * s, 0.092 + 0.5 * s, 0.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=2, help="sweeps per launcher, best counts")
    args = parser.parse_args()
    best = {launcher: math.inf for launcher in LAUNCHERS}
    outcomes: dict[str, int] = {}
    run_wall_s = 0.0
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for i in range(args.repeats):
            for launcher in LAUNCHERS:
                sweep_dir = tmp / f"{launcher}{i}"
                best[launcher] = min(best[launcher], sweep(args.runs, launcher, sweep_dir))
                table = pd.read_csv(sweep_dir / "results.csv")
                outcomes = table["outcome"].value_counts().to_dict()
                run_wall_s = float(table["wall_time_s"].mean())
        # what a sweep command costs besides its jobs: a one-job sweep's wall time less its
        # job's (start-up, the master config, the workers, the results table at the end)
        # (alternating, the least of the repeats: like the sweeps', noise only adds)
        startup_s = {launcher: math.inf for launcher in LAUNCHERS}
        for i in range(args.repeats):
            for launcher in LAUNCHERS:
                one_dir = tmp / f"one_{launcher}{i}"
                wall_s = sweep(1, launcher, one_dir)
                job_s = float(pd.read_csv(one_dir / "results.csv")["wall_time_s"].iloc[0])
                startup_s[launcher] = min(startup_s[launcher], round(wall_s - job_s, 2))
        costs = fixed_costs(tmp)
    per_minute = {k: round(60.0 * args.runs / v, 1) for k, v in best.items()}
    # The jobs' part of each sweep (its time less its command's fixed cost), and what the pool
    # would reach over the basic launcher were its jobs shared perfectly between the cores:
    # the fixed cost bounds the whole sweep's ratio however fast the jobs get.
    cores = os.cpu_count() or 1
    jobs_basic_s = best["basic"] - startup_s["basic"]
    jobs_pool_s = best["pool"] - startup_s["pool"]
    bound = best["basic"] / (startup_s["pool"] + jobs_basic_s / cores)
    results = {
        "runs": args.runs,
        "cores": os.cpu_count(),
        "wall_s": {k: round(v, 2) for k, v in best.items()},
        "runs_per_minute": per_minute,
        "joblib_over_basic": round(best["basic"] / best["joblib"], 2),
        "pool_over_basic": round(best["basic"] / best["pool"], 2),
        "jobs_pool_over_basic": round(jobs_basic_s / jobs_pool_s, 2),
        "pool_over_basic_perfectly_shared": round(bound, 2),
        "run_wall_s_mean": round(run_wall_s, 3),
        "outcomes": outcomes,
        "fixed_cost_ms": costs,
        "sweep_startup_s": startup_s,
    }
    print(f"{args.runs} lab3 runs, recording on, {results['cores']} cores:")
    for launcher in LAUNCHERS:
        print(
            f"  {launcher:>7}: {best[launcher]:6.1f} s, {per_minute[launcher]:6.1f} runs a minute"
        )
    print(
        f"  joblib / basic {results['joblib_over_basic']}x, pool / basic "
        f"{results['pool_over_basic']}x; a run alone "
        f"{results['run_wall_s_mean']} s (its wall_time_s); outcomes {outcomes}"
    )
    print(
        f"  the jobs alone (each sweep less its command's fixed cost): pool / basic "
        f"{results['jobs_pool_over_basic']}x; the whole sweep's pool / basic with its jobs "
        f"shared perfectly between {cores} cores: {results['pool_over_basic_perfectly_shared']}x"
    )
    print("  fixed cost a job pays (ms): " + ", ".join(f"{k} {v}" for k, v in costs.items()))
    print(
        "  a sweep command besides its jobs (a one-job sweep less its job, s): "
        + ", ".join(f"{k} {v}" for k, v in startup_s.items())
    )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
