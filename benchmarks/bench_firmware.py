"""The firmware's control core: its worst-case control step in AVR cycles (simavr), and
controller.implementation=firmware against python in the simulator (DESIGN section 6: the
control step a small fraction of the 50 ms loop; the firmware within 1.5x of python).

Cycles: firmware/simavr/run_vectors.py runs every golden scenario on the emulated
ATmega328P (16 MHz) and counts each control step's cycles. Speed: the same lab3 runs (no
recording) with either implementation, alternated in one process, by wall time.
Prints both tables and writes benchmarks/results/firmware.json.
Usage: python benchmarks/bench_firmware.py [--runs 3]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "firmware.json"


def cycles(out_json: Path) -> list[dict[str, object]]:
    subprocess.run(
        [
            sys.executable,
            str(ROOT / "firmware" / "simavr" / "run_vectors.py"),
            "--json",
            str(out_json),
        ],
        check=True,
    )
    results: list[dict[str, object]] = json.loads(out_json.read_text())
    return results


def speed(runs: int) -> dict[str, float]:
    """Mean wall seconds of a lab3 run per implementation, alternating runs."""
    from mazebot_lab import runner
    from mazebot_lab.firmware.__main__ import compose

    times: dict[str, list[float]] = {"python": [], "firmware": []}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(runs):
            for implementation in times:
                cfg = compose(
                    [
                        "maze=lab3",
                        f"seed={seed}",
                        "backend.record=false",
                        f"controller.implementation={implementation}",
                    ]
                )
                begin = time.perf_counter()
                with contextlib.redirect_stdout(io.StringIO()):
                    runner.run(cfg, Path(tmp) / f"{implementation}_{seed}", ROOT, False)
                times[implementation].append(time.perf_counter() - begin)
    return {k: sum(v) / len(v) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    step = cycles(RESULTS.with_name("firmware_cycles.json"))
    worst = max(int(str(r["max_cycles"])) for r in step)
    wall = speed(args.runs)
    print()
    print(f"{'implementation':<15} {'lab3 run wall s':>16}")
    for name, seconds in wall.items():
        print(f"{name:<15} {seconds:>16.2f}")
    ratio = wall["firmware"] / wall["python"]
    print(
        f"firmware / python: {ratio:.2f}x; worst control step {worst} cycles = "
        f"{worst / 16:.0f} us = {worst / 16 / 50_000:.2%} of the 50 ms period"
    )
    RESULTS.write_text(
        json.dumps({"cycles": step, "wall_s": wall, "firmware_over_python": ratio}, indent=1) + "\n"
    )


if __name__ == "__main__":
    main()
