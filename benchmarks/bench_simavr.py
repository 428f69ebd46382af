"""backend=simavr's real-time factor against simavr running the firmware alone.

Side by side, alternated in one process, each the median of ``--repeats``:

- ``firmware alone``: the harness runs build/mazebot.elf for ``--seconds`` of emulated time
  with no world (its pins at rest, the sensors' default answers in C): the emulation's own
  speed, the floor of anything built on it;
- ``firmware + callbacks``: the same with the Python callbacks of the lock step answering
  every QTR and magnetometer read (constant values): what crossing into Python costs;
- ``backend=simavr``: a whole lab1 run (``python -m mazebot_lab maze=lab1 backend=simavr``
  as ``runner.run`` does it), with and without recording, by its summary's ``wall_time_s``;
- ``backend=sim, firmware core``: the same run on the sim backend with
  controller.implementation=firmware, for scale.

The real-time factor is emulated (simulated) seconds per wall second; the ratio column is
each row's factor over the firmware alone's. Prints the table and writes
benchmarks/results/simavr.json. Usage: python benchmarks/bench_simavr.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "simavr.json"


def firmware_alone(seconds: float, callbacks: bool) -> float:
    """Wall seconds to emulate ``seconds`` of the firmware with no world."""
    from mazebot_lab.backends.simavr_harness import F_CPU_HZ, Harness, build_firmware
    from mazebot_lab.firmware.__main__ import compose

    harness = Harness(*build_firmware(compose(["maze=lab1"])))
    harness.set_encoders(100.0, 0.0, 0.0)
    if callbacks:
        harness.on_qtr(lambda _cycle, _emitters: (2000.0, 2000.0, 60.0, 60.0))
        harness.on_mag(lambda _cycle: (-10.0, -120.0, -230.0))
    begin = time.perf_counter()
    harness.run(round(seconds * F_CPU_HZ))
    wall = time.perf_counter() - begin
    harness.close()
    return wall


def whole_run(backend: str, record: bool) -> tuple[float, float, str]:
    """(sim seconds, wall seconds, outcome) of a lab1 run."""
    from mazebot_lab import runner
    from mazebot_lab.firmware.__main__ import compose

    overrides = ["maze=lab1", f"backend={backend}", f"backend.record={str(record).lower()}"]
    if backend == "sim":
        overrides.append("controller.implementation=firmware")
    cfg = compose(overrides)
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()):
        summary = runner.run(cfg, Path(tmp), ROOT, show_maze=False)
    return summary.sim_time_s or 0.0, summary.wall_time_s or 0.0, summary.outcome


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=20.0, help="emulated s, firmware alone")
    args = parser.parse_args()
    from mazebot_lab.backends.simavr_harness import unavailable_reason

    reason = unavailable_reason()
    if reason is not None:
        print(f"error: backend=simavr: {reason}", file=sys.stderr)
        return 2
    load_before = os.getloadavg()[0]
    firmware_alone(0.1, False)  # build, and warm the caches
    whole_run("simavr", False)
    rows: dict[str, dict[str, list[float]]] = {
        name: {"sim_s": [], "wall_s": []}
        for name in (
            "firmware alone",
            "firmware + callbacks",
            "backend=simavr, recording",
            "backend=simavr, no recording",
            "backend=sim, firmware core, recording",
        )
    }
    outcomes: dict[str, str] = {}
    for _ in range(args.repeats):
        for name in rows:
            if name.startswith("firmware"):
                sim_s = args.seconds
                wall_s = firmware_alone(sim_s, callbacks="callbacks" in name)
            else:
                backend = "simavr" if "simavr" in name else "sim"
                sim_s, wall_s, outcomes[name] = whole_run(backend, "no recording" not in name)
            rows[name]["sim_s"].append(sim_s)
            rows[name]["wall_s"].append(wall_s)
    table = []
    alone = statistics.median(
        s / w
        for s, w in zip(
            rows["firmware alone"]["sim_s"], rows["firmware alone"]["wall_s"], strict=True
        )
    )
    for name, row in rows.items():
        factor = statistics.median(s / w for s, w in zip(row["sim_s"], row["wall_s"], strict=True))
        table.append(
            {
                "what": name,
                "sim_s": round(statistics.median(row["sim_s"]), 3),
                "wall_s": round(statistics.median(row["wall_s"]), 3),
                "real_time_factor": round(factor, 2),
                "of_firmware_alone": round(factor / alone, 3),
                "outcome": outcomes.get(name, ""),
            }
        )
    print(f"{'':40} {'sim s':>8} {'wall s':>8} {'x real':>8} {'of alone':>9}  outcome")
    for r in table:
        print(
            f"{r['what']:40} {r['sim_s']:>8.2f} {r['wall_s']:>8.2f} {r['real_time_factor']:>8.2f} "
            f"{r['of_firmware_alone']:>9.3f}  {r['outcome']}"
        )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(
        json.dumps(
            {
                "benchmark": "simavr",
                "date": datetime.now(UTC).isoformat(timespec="seconds"),
                "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
                "python": platform.python_version(),
                "repeats": args.repeats,
                # other work on the machine slows every row alike; the ratios stand
                "load_average_1m": [round(load_before, 2), round(os.getloadavg()[0], 2)],
                "rows": table,
            },
            indent=1,
        )
        + "\n"
    )
    print(f"load average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after (2 cores here)")
    print(f"wrote {RESULTS.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
