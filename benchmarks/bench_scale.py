"""Costs that must stay flat as the work grows (DESIGN section 6).

- Long runs: the 16x16 uk2019f with recording on, driven for 1, 10 and 60 simulated
  minutes (the robot starts halfway along the route from the start to the goal, and the user
  moves the target between those two every 5 s, so it drives back and forth along the route
  and never arrives; the run ends at ``backend.max_sim_time_s``). Each runs in a fresh
  process, twice (the rounds interleaved, the quicker kept): its peak memory (ru_maxrss)
  under 400 MB, its wall time linear in simulated time (the wall time each added simulated
  second costs, from one length to the next, stays the same).
- ``load_log`` of the longest run's log (about a million messages at an hour): under 10 s
  and under 1 GB, in a fresh process.
- ``aggregate`` of generated sweep directories of 1,000, 3,000 and 10,000 jobs (each an
  ``overrides.yaml`` and a ``summary.json`` like a lab3 run's): under 30 s at 10,000 and
  memory that does not grow with the job count, each in a fresh process.

Prints a table and writes benchmarks/results/scale.json.
Usage: python benchmarks/bench_scale.py [--minutes 1 10 60] [--jobs 1000 3000 10000] [--repeats 2]
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import itertools
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "scale.json"
MAZES_DIR = Path(os.environ.get("MAZEBOT_MAZES_DIR", ROOT.parent / "shared" / "mazes"))
LONG_RUN_MAZE = "uk2019f.txt"  # 16 x 16, 94 steps from the start to the goal
MOVE_EVERY_S = 5.0  # about 3 cells of straight driving
Cell = tuple[int, int]


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def child(argv: list[str]) -> dict[str, Any]:
    """Run this script's ``argv`` in a fresh process; the JSON line it prints."""
    done = subprocess.run(
        [sys.executable, __file__, *argv], cwd=ROOT, check=True, capture_output=True, text=True
    )
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


# ------------------------------------------------------------------ in the child process


def middle_of_route(maze: Any, a: Cell, b: Cell) -> tuple[Cell, Any]:
    """The cell halfway along a shortest route from ``a`` to ``b``, and the heading there
    toward ``b``."""
    came: dict[Cell, tuple[Cell, Any] | None] = {a: None}
    queue = collections.deque([a])
    while queue:
        cell = queue.popleft()
        for heading, nxt in maze.open_neighbours(cell):
            if nxt not in came:
                came[nxt] = (cell, heading)
                queue.append(nxt)
    route: list[tuple[Cell, Any]] = []
    cell = b
    while (step := came[cell]) is not None:
        route.append(step)
        cell = step[0]
    route.reverse()  # (cell, heading to the next one) from a to b
    return route[len(route) // 2]


def long_run(minutes: float, run_dir: Path) -> dict[str, Any]:
    from hydra import compose, initialize_config_module

    from mazebot_lab.config.build import build_run_config
    from mazebot_lab.config.schema import TargetChange
    from mazebot_lab.config.store import register
    from mazebot_lab.maze.load import load_maze
    from mazebot_lab.runner import run

    register()
    seconds = 60.0 * minutes
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        overrides = [
            "maze=file", f"maze.path={MAZES_DIR / LONG_RUN_MAZE}",
            f"backend.max_sim_time_s={seconds}", "task.max_replans=1000000",
        ]  # fmt: skip
        cfg = build_run_config(compose("config", overrides=overrides))
    maze = load_maze(cfg.maze, ROOT)
    ends = (maze.start or (0, 0), maze.goals[0])
    middle, heading = middle_of_route(maze, *ends)
    # The target moves between the route's two ends sooner than the robot, starting halfway
    # between them, can get to either: it turns back and forth along the route.
    moves = [
        TargetChange(target=list(ends[k % 2]), time_s=MOVE_EVERY_S * (k + 1))
        for k in range(int(seconds / MOVE_EVERY_S))
    ]
    task = dataclasses.replace(
        cfg.task, start=list(middle), heading=heading, target=list(ends[1]), target_changes=moves
    )
    cfg = dataclasses.replace(cfg, task=task)
    summary = run(cfg, run_dir, ROOT, show_maze=False)
    return {
        "minutes": minutes,
        "maze": LONG_RUN_MAZE,
        "outcome": summary.outcome,
        "sim_time_s": summary.sim_time_s,
        "wall_time_s": round(summary.wall_time_s, 2),
        "replans": summary.replans,
        "peak_MB": round(peak_mb(), 1),
        "log_MiB": round((run_dir / "run.mcap").stat().st_size / 2**20, 1),
    }


def load(path: Path) -> dict[str, Any]:
    from mazebot_lab.logs.loader import load_log

    before_mb = peak_mb()
    begin = time.perf_counter()
    log = load_log(path)
    seconds = time.perf_counter() - begin
    return {
        "messages": int(sum(len(frame) for frame in log.values())),
        "load_s": round(seconds, 2),
        "peak_MB": round(peak_mb(), 1),
        "peak_before_MB": round(before_mb, 1),
    }


def make_sweep(sweep_dir: Path, jobs: int) -> None:
    """A sweep directory of ``jobs`` finished lab3 jobs, as Hydra and the runner leave it."""
    sweep_dir.mkdir(parents=True)
    (sweep_dir / "multirun.yaml").write_text("hydra:\n  mode: MULTIRUN\n")
    summary = {
        "outcome": "reached_target", "reached_target": True, "collisions": 0,
        "sim_time_s": 27.1, "wall_time_s": 0.4, "start": [0, 0], "heading": "N",
        "target": [3, 3], "planned_cells": [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [3, 3]],
        "actions": [0, 0, 2, 0, 1, 4], "final_cell": [3, 3], "replans": 0, "frames": 543,
        "maze": "lab3", "planner": "bfs", "backend": "sim", "controller": "yaw_tolerant",
        "implementation": "python", "shortest_path_cells": 12, "border_detections": 11,
        "false_borders": 0, "missed_borders": 0, "plan_requests": 11,
        "plan_request_min_body_fraction": 0.55, "reason": None, "error": None,
        "extra": {"link_lost": 0},
    }  # fmt: skip
    for i in range(jobs):
        job = sweep_dir / f"{i}_lighting=standard,seed={i}"
        (job / ".hydra").mkdir(parents=True)
        (job / ".hydra" / "overrides.yaml").write_text(f"- lighting=standard\n- seed={i}\n")
        summary["seed"] = i
        summary["sim_time_s"] = 27.1 + (i % 7) * 0.05
        (job / "summary.json").write_text(json.dumps(summary, indent=2))


def aggregate_dir(sweep_dir: Path) -> dict[str, Any]:
    from mazebot_lab.sweep.aggregate import write_results

    before_mb = peak_mb()
    begin = time.perf_counter()
    results = write_results(sweep_dir)
    return {
        "jobs": results.jobs,
        "aggregate_s": round(time.perf_counter() - begin, 2),
        "peak_MB": round(peak_mb(), 1),
        "peak_before_MB": round(before_mb, 1),
    }


# ------------------------------------------------------------------ the benchmark


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] in ("--child-run", "--child-load", "--child-aggregate"):
        what, arg = sys.argv[1], sys.argv[2]
        if what == "--child-run":
            result = long_run(float(arg), Path(sys.argv[3]))
        elif what == "--child-load":
            result = load(Path(arg))
        else:
            result = aggregate_dir(Path(arg))
        print(json.dumps(result))
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, nargs="+", default=[1, 10, 60])
    parser.add_argument("--jobs", type=int, nargs="+", default=[1000, 3000, 10000])
    parser.add_argument("--repeats", type=int, default=2, help="runs of each length, best kept")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        # each length run `repeats` times, the rounds interleaved, the quickest kept: other
        # work on the machine only ever slows a run down
        best: dict[float, dict[str, Any]] = {}
        for _ in range(args.repeats):
            for minutes in sorted(args.minutes):
                run_dir = tmp / f"run{minutes:g}"
                shutil.rmtree(run_dir, ignore_errors=True)
                r = child(["--child-run", str(minutes), str(run_dir)])
                if minutes not in best or r["wall_time_s"] < best[minutes]["wall_time_s"]:
                    best[minutes] = r
        runs = [best[minutes] for minutes in sorted(args.minutes)]
        for minutes, r in zip(sorted(args.minutes), runs, strict=True):
            print(
                f"{minutes:5g} min run: {r['outcome']}, {r['wall_time_s']} s wall "
                f"({1000 * r['wall_time_s'] / r['sim_time_s']:.1f} ms per sim s), "
                f"peak {r['peak_MB']} MB, log {r['log_MiB']} MiB",
                flush=True,
            )
        longest = tmp / f"run{max(args.minutes):g}" / "run.mcap"
        loaded = child(["--child-load", str(longest)])
        print(
            f"load_log of the {max(args.minutes):g} min log: {loaded['messages']} messages in "
            f"{loaded['load_s']} s, peak {loaded['peak_MB']} MB",
            flush=True,
        )
        aggregated = []
        for jobs in sorted(args.jobs):
            sweep_dir = tmp / f"sweep{jobs}"
            make_sweep(sweep_dir, jobs)
            aggregated.append(child(["--child-aggregate", str(sweep_dir)]))
            a = aggregated[-1]
            print(
                f"aggregate of {jobs} jobs: {a['aggregate_s']} s, peak {a['peak_MB']} MB "
                f"({a['peak_before_MB']} MB before)",
                flush=True,
            )
    # Linear in simulated time: a fixed start (imports on first use, the picture) plus a cost
    # per simulated second that stays the same from one length to the next.
    marginal = [
        (b["wall_time_s"] - a["wall_time_s"]) / (b["sim_time_s"] - a["sim_time_s"])
        for a, b in itertools.pairwise(runs)
    ]
    results = {
        "cores": os.cpu_count(),
        "long_runs": runs,
        "marginal_ms_per_sim_s": [round(1000 * m, 2) for m in marginal],
        "marginal_last_over_first": round(marginal[-1] / marginal[0], 2) if marginal else None,
        "load_log": loaded,
        "aggregate": aggregated,
    }
    print(
        f"wall time per added simulated second: {results['marginal_ms_per_sim_s']} ms "
        f"(last over first {results['marginal_last_over_first']}; 1 = linear)"
    )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
