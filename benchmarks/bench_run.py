"""Whole runs, as ``summary.json``'s ``wall_time_s`` measures them (DESIGN section 6: at
least 400x real time on a 16x16 competition maze and 200x on lab3, recording adding at
most 15 %).

Each run goes through ``runner.run`` exactly as the command line's (load the maze, plan,
drive, record ``run.mcap``, match the borders, draw ``trajectory.png``, write
``summary.json``); only the config's composition is left out (``bench_sweep.py`` measures
it). Runs with recording on and off are interleaved, the best of each counts (other work
on the machine only ever slows a run down). The process is warmed up by one run first, as
a sweep's worker or the console is after its first job; that first run's time is reported
too. A cProfile of one recorded run of each maze says where the time goes.

Prints a table and writes benchmarks/results/run.json.
Usage: python benchmarks/bench_run.py [--repeats 3] [--maze16 uk2019f.txt] [--no-profile]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import math
import os
import pstats
import tempfile
import time
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_module

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.runner import run
from mazebot_lab.summary import Summary

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "run.json"
MAZES_DIR = Path(os.environ.get("MAZEBOT_MAZES_DIR", ROOT.parent / "shared" / "mazes"))
# The parts of a run the profile names, by the function that does them (file:function).
PARTS = {
    # one C call under the usual reading (emitters on, steady light): Period.step_frame
    "simulator (physics, motors, encoders, sensors)": "simulator.py:step_control",
    "onboard controller": "controller.py:step",
    "recording (JSON, protobuf, MCAP)": "recorder.py:write*",
    "trajectory.png": "trajectory.py:plot_trajectory",
    "border matching": "runner.py:match_to_truth",
    "config as YAML (log metadata)": "build.py:to_yaml",
    "planning": "route.py:plan",
}


def compose_run(overrides: list[str]) -> RunConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=overrides))


def one_run(cfg: RunConfig, tmp: Path, name: str) -> Summary:
    run_dir = tmp / name
    summary = run(cfg, run_dir, ROOT, show_maze=False)
    return summary


def profile_parts(cfg: RunConfig, tmp: Path) -> dict[str, float]:
    """Each part's share of one recorded run's time under cProfile (cumulative, %)."""
    profiler = cProfile.Profile()
    begin = time.perf_counter()
    profiler.enable()
    one_run(cfg, tmp, "profiled")
    profiler.disable()
    total_s = time.perf_counter() - begin
    stats: Any = pstats.Stats(profiler).stats  # {(file, line, function): (cc, nc, tt, ct, callers)}
    shares: dict[str, float] = {}
    for part, where in PARTS.items():
        file_name, function = where.split(":")
        cumulative_s = 0.0
        for (path, _line, name), (_cc, _nc, _tt, ct, callers) in stats.items():
            if not path.endswith("/" + file_name):
                continue
            matches = name.startswith(function[:-1]) if function.endswith("*") else name == function
            # a recursive or nested call of the same part is counted once, at its outermost
            outer = not any(c[0] == path and c[2].startswith(function.rstrip("*")) for c in callers)
            if matches and outer:
                cumulative_s += ct
        shares[part] = round(100.0 * cumulative_s / total_s, 1)
    shares["everything else"] = round(100.0 - sum(shares.values()), 1)
    return shares


def measure(label: str, overrides: list[str], repeats: int, profile: bool) -> dict[str, Any]:
    recorded = compose_run(overrides)
    unrecorded = compose_run([*overrides, "backend.record=false"])
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        first = one_run(recorded, tmp, "first")  # warms the process up (imports, caches)
        best = {"recorded": math.inf, "unrecorded": math.inf}
        summary = first
        for i in range(repeats):
            for kind, cfg in (("recorded", recorded), ("unrecorded", unrecorded)):
                summary = one_run(cfg, tmp, f"{kind}{i}")
                best[kind] = min(best[kind], summary.wall_time_s)
        parts = profile_parts(recorded, tmp) if profile else {}
    sim_s = summary.sim_time_s
    return {
        "maze": label,
        "outcome": summary.outcome,
        "sim_time_s": sim_s,
        "frames": summary.frames,
        "first_run_wall_s": round(first.wall_time_s, 3),
        "first_run_real_time_factor": round(sim_s / first.wall_time_s, 1),
        "recorded_wall_s": round(best["recorded"], 3),
        "unrecorded_wall_s": round(best["unrecorded"], 3),
        "recorded_real_time_factor": round(sim_s / best["recorded"], 1),
        "unrecorded_real_time_factor": round(sim_s / best["unrecorded"], 1),
        "recording_overhead_pct": round(100.0 * (best["recorded"] / best["unrecorded"] - 1), 1),
        "profile_pct": parts,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of each kind, the best counts")
    parser.add_argument("--maze16", default="uk2019f.txt", help="a 16x16 maze in the shared mazes")
    parser.add_argument("--no-profile", action="store_true", help="skip the cProfile run")
    args = parser.parse_args()
    maze16 = MAZES_DIR / args.maze16
    cases = [
        ("lab3", ["maze=lab3"]),
        (maze16.stem, ["maze=file", f"maze.path={maze16}", "backend.max_sim_time_s=900"]),
    ]
    rows = [measure(label, o, args.repeats, not args.no_profile) for label, o in cases]
    print(
        f"{'maze':>14} {'outcome':>15} {'sim s':>7} {'recorded':>10} {'unrecorded':>11} "
        f"{'recording':>10} {'first run':>10}"
    )
    for r in rows:
        print(
            f"{r['maze']:>14} {r['outcome']:>15} {r['sim_time_s']:7.1f} "
            f"{r['recorded_real_time_factor']:9.1f}x {r['unrecorded_real_time_factor']:10.1f}x "
            f"{r['recording_overhead_pct']:+9.1f}% {r['first_run_real_time_factor']:9.1f}x"
        )
    for r in rows:
        if r["profile_pct"]:
            split = ", ".join(f"{k} {v}%" for k, v in r["profile_pct"].items())
            print(f"{r['maze']} (recorded, under cProfile): {split}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    results = {"cores": os.cpu_count(), "repeats": args.repeats, "runs": rows}
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
