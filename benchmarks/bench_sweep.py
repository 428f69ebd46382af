"""A sweep of lab3 runs on this machine's cores (DESIGN section 6: 40 runs on 2 cores at
least 100 runs a minute).

Runs ``python -m mazebot_lab -m maze=lab3 'seed=range(N)' hydra/launcher=joblib`` into a
temporary sweep directory, with recording on (as a user's sweep records), and times it
from the command's start to its end: Hydra's start-up, the joblib workers, every run and
the results table included. Prints runs a minute and the outcomes, and writes
benchmarks/results/sweep.json.
Usage: python benchmarks/bench_sweep.py [--runs 40]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "sweep.json"


def sweep(runs: int, sweep_dir: Path) -> float:
    """Wall seconds of one lab3 sweep of ``runs`` seeds into ``sweep_dir``."""
    command = [
        sys.executable,
        "-m",
        "mazebot_lab",
        "-m",
        "maze=lab3",
        f"seed=range({runs})",
        "hydra/launcher=joblib",
        f"hydra.sweep.dir={sweep_dir}",
    ]
    begin = time.perf_counter()
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True, env=dict(os.environ))
    return time.perf_counter() - begin


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=40)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        seconds = sweep(args.runs, Path(tmp) / "sweep")
        table = pd.read_csv(Path(tmp) / "sweep" / "results.csv")
    results = {
        "runs": args.runs,
        "cores": os.cpu_count(),
        "wall_s": round(seconds, 2),
        "runs_per_minute": round(60.0 * args.runs / seconds, 1),
        "run_wall_s_mean": round(float(table["wall_time_s"].mean()), 3),
        "outcomes": table["outcome"].value_counts().to_dict(),
    }
    print(
        f"{args.runs} lab3 runs on {results['cores']} cores in {seconds:.1f} s: "
        f"{results['runs_per_minute']} runs a minute (a run alone {results['run_wall_s_mean']} s); "
        f"outcomes {results['outcomes']}"
    )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
