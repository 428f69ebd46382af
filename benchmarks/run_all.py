"""Every benchmark in one go (``make bench``), then the DESIGN section 6 targets against
what was measured, in one table (benchmarks/results/all.json).

Each benchmark runs in its own process with the sizes below (about 10 minutes in all on a
quiet 2-core machine; ``--quick`` for a smoke run of a minute or two). Each figure is a
ratio or a time measured side by side within one benchmark's run.
Usage: python benchmarks/run_all.py [--quick] [--only physics run ...] [--table]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
# name: (arguments, quick arguments)
BENCHMARKS: dict[str, tuple[list[str], list[str]]] = {
    "physics": (["--seconds", "100", "--repeats", "5", "--rates", "200"],
                ["--seconds", "5", "--repeats", "2", "--rates", "200"]),
    "run": (["--repeats", "7"], ["--repeats", "1", "--no-profile"]),
    "sweep": (["--runs", "40"], ["--runs", "6"]),
    "scale": (["--minutes", "1", "10", "60", "--jobs", "1000", "3000", "10000"],
              ["--minutes", "0.5", "2", "--jobs", "200", "1000"]),
    "log_load": (["--messages", "200000"], ["--messages", "30000", "--repeats", "1"]),
    "planning": ([], ["--repeats", "1"]),
    "camera": ([], ["--images", "10"]),
    "firmware": ([], ["--runs", "1"]),
}  # fmt: skip


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def read(name: str) -> dict[str, Any]:
    path = RESULTS / f"{name}.json"
    if not path.exists():
        return {}
    result: dict[str, Any] = json.loads(path.read_text())
    return result


def targets() -> list[tuple[str, str, Any, bool | None]]:
    """(what, target, measured, met) from the benchmarks' JSON files; met None: reported
    only, or not measured."""
    rows: list[tuple[str, str, Any, bool | None]] = []

    def add(
        what: str, target: str, get: Callable[[], Any], ok: Callable[[Any], bool] | None
    ) -> None:
        """A row; ``ok`` None for a figure that is reported, not held to a target."""
        try:
            value = get()
        except (KeyError, IndexError, TypeError, ZeroDivisionError):
            rows.append((what, target, "not measured", None))
            return
        shown = round(value, 2) if isinstance(value, float) else value
        rows.append((what, target, shown, None if ok is None else bool(ok(value))))

    physics, run, sweep, scale = read("physics"), read("run"), read("sweep"), read("scale")
    add(
        "simulator step / physics floor (compiled steps)",
        "<= 2",
        lambda: physics["runs"][0]["ratio_simulator_to_floor"],
        lambda v: v <= 2,
    )
    add(
        "simulator step / the floor stepped from Python",
        "(reported)",
        lambda: physics["runs"][0]["ratio_simulator_to_floor_python"],
        None,
    )
    add(
        "reflectance read / floor's control period",
        "(reported)",
        lambda: physics["sensors"]["reflectance_read_over_floor_period"],
        None,
    )
    runs = {r["maze"]: r for r in run.get("runs", [])}
    lab3 = runs.get("lab3", {})
    maze16 = next((r for name, r in runs.items() if name != "lab3"), {})
    add(
        "lab3 run, recorded (x real time)",
        ">= 200",
        lambda: lab3["recorded_real_time_factor"],
        lambda v: v >= 200,
    )
    add(
        "16x16 run, recorded (x real time)",
        ">= 400",
        lambda: maze16["recorded_real_time_factor"],
        lambda v: v >= 400,
    )
    add(
        "recording overhead, 16x16 (%)",
        "<= 15",
        lambda: maze16["recording_overhead_pct"],
        lambda v: v <= 15,
    )
    add(
        "recording overhead, lab3 (%)",
        "<= 15",
        lambda: lab3["recording_overhead_pct"],
        lambda v: v <= 15,
    )
    add(
        f"{sweep.get('runs', 40)}-run lab3 sweep, pool launcher (runs/min)",
        ">= 200",
        lambda: sweep["runs_per_minute"]["pool"],
        lambda v: v >= 200,
    )
    add("pool / basic launcher", ">= 1.8", lambda: sweep["pool_over_basic"], lambda v: v >= 1.8)
    add(
        "pool / basic: the jobs alone; the sweep, jobs shared perfectly",
        "(reported)",
        lambda: "{}; {}".format(
            sweep["jobs_pool_over_basic"], sweep["pool_over_basic_perfectly_shared"]
        ),
        None,
    )
    add(
        f"{sweep.get('runs', 40)}-run lab3 sweep, joblib (runs/min); joblib / basic",
        "(reported)",
        lambda: "{}; {}".format(sweep["runs_per_minute"]["joblib"], sweep["joblib_over_basic"]),
        None,
    )
    add(
        "a sweep command besides its jobs, basic / joblib / pool (s)",
        "(reported)",
        lambda: "{basic} / {joblib} / {pool}".format(**sweep["sweep_startup_s"]),
        None,
    )
    add(
        "a job's composition, Hydra's / a sweep job's (ms)",
        "(reported)",
        lambda: "{compose_ms} / {sweep_compose_ms}".format(**sweep["fixed_cost_ms"]),
        None,
    )
    add(
        "trajectory.png, a process's first of a maze / later ones (ms)",
        "(reported)",
        lambda: "{trajectory_png_first_ms} / {trajectory_png_ms}".format(**sweep["fixed_cost_ms"]),
        None,
    )
    add(
        "longest run's peak memory (MB)",
        "< 400",
        lambda: scale["long_runs"][-1]["peak_MB"],
        lambda v: v < 400,
    )
    add(
        "added sim s cost, last step / first (linear)",
        "about 1",
        lambda: scale["marginal_last_over_first"],
        lambda v: 0.75 <= v <= 1.25,
    )
    add(
        "longest run's outcome",
        "timeout (drove all along)",
        lambda: scale["long_runs"][-1]["outcome"],
        lambda v: v == "timeout",
    )
    add(
        "load_log of the longest log (s)",
        "< 10",
        lambda: scale["load_log"]["load_s"],
        lambda v: v < 10,
    )
    add(
        "load_log peak memory (MB)",
        "< 1000",
        lambda: scale["load_log"]["peak_MB"],
        lambda v: v < 1000,
    )
    add(
        "aggregate, largest sweep (s)",
        "< 30",
        lambda: scale["aggregate"][-1]["aggregate_s"],
        lambda v: v < 30,
    )
    add(
        "aggregate peak memory growth, smallest to largest sweep (MB)",
        "flat (< 10)",
        lambda: round(scale["aggregate"][-1]["peak_MB"] - scale["aggregate"][0]["peak_MB"], 1),
        lambda v: v < 10,
    )
    return rows  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes: a smoke run")
    parser.add_argument("--only", nargs="+", choices=list(BENCHMARKS), help="these benchmarks")
    parser.add_argument(
        "--table", action="store_true", help="run nothing: the table of the results on disk"
    )
    args = parser.parse_args()
    began = time.perf_counter()
    seconds: dict[str, float] = {}
    failed: list[str] = []
    for name in [] if args.table else args.only or list(BENCHMARKS):
        full, quick = BENCHMARKS[name]
        print(f"== bench_{name}.py", flush=True)
        start = time.perf_counter()
        script = ROOT / "benchmarks" / f"bench_{name}.py"
        done = subprocess.run([sys.executable, str(script), *(quick if args.quick else full)])
        seconds[name] = round(time.perf_counter() - start, 1)
        if done.returncode != 0:
            failed.append(name)
    total_s = time.perf_counter() - began
    rows = targets()
    print(f"\n{'target':<54} {'wanted':>16} {'measured':>14}  met")
    for what, wanted, value, met in rows:
        mark = "-" if met is None else ("yes" if met else "NO")
        print(f"{what:<54} {wanted:>16} {value!s:>14}  {mark}")
    each = ", ".join(f"{k} {v} s" for k, v in seconds.items())
    print(f"all benchmarks: {total_s:.0f} s ({each})")
    summary = {
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(),
                    "python": platform.python_version(), "system": platform.platform()},
        "quick": args.quick,
        "seconds": seconds,
        "total_s": round(total_s, 1),
        "failed": failed,
        "targets": [{"what": w, "wanted": t, "measured": v, "met": m} for w, t, v, m in rows],
    }  # fmt: skip
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "all.json").write_text(json.dumps(summary, indent=2) + "\n")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
