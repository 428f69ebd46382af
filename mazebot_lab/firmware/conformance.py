"""Conformance: the recorded frames of a set of runs replayed through both controllers.

``python -m mazebot_lab.firmware conformance [--seeds N] [--out DIR]`` records every lab
maze with N seeds, sunlight with both reflectance modes and magnetic clutter with both
border strategies, each with the default controller and its literal reading (no hold, no
settling, posts in one frame, entrance from the detection), half of them driven by the
firmware's core and half by the Python controller; then replays each log through both
implementations. Exit 0 when every tick of every log agrees with both.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mazebot_lab import runner
from mazebot_lab.backends.replay import replay_log
from mazebot_lab.robot.tables import IMPLEMENTATIONS

LABS = ("lab1", "lab2", "lab3", "lab4", "lab5")
# The paper read literally (controller=paper), beside the default (controller=yaw_tolerant).
LITERAL = ("controller=paper",)
CONTROLLERS: dict[str, tuple[str, ...]] = {"default": (), "literal": LITERAL}
CLUTTER = ("landmarks.clutter.sources_per_cell=2", "landmarks.clutter.moment_Am2=0.3")


def run_set(seeds: int) -> dict[str, tuple[str, ...]]:
    """The runs by name: their overrides."""
    worlds: dict[str, tuple[str, ...]] = {}
    for maze in LABS:
        for seed in range(seeds):
            worlds[f"{maze}_s{seed}"] = (f"maze={maze}", f"seed={seed}")
    for mode in ("on", "on_and_off"):
        worlds[f"sunlight_{mode}"] = (
            "maze=lab3",
            "lighting=sunlight",
            f"sensors.reflectance.mode={mode}",
        )
    for strategy in ("y_and_posts", "y_and_z"):
        worlds[f"clutter_{strategy}"] = ("maze=lab3", f"localization={strategy}", *CLUTTER)
    runs: dict[str, tuple[str, ...]] = {}
    for i, (world, overrides) in enumerate(worlds.items()):
        for j, (controller, switches) in enumerate(CONTROLLERS.items()):
            implementation = IMPLEMENTATIONS[(i + j) % len(IMPLEMENTATIONS)]
            runs[f"{world}_{controller}_{implementation}"] = (
                *overrides,
                *switches,
                f"controller.implementation={implementation}",
            )
    return runs


@dataclass(frozen=True)
class Conformance:
    """One log replayed through each implementation."""

    name: str
    outcome: str
    ticks: int
    diverged: dict[str, int]  # differing ticks by implementation

    @property
    def agreed(self) -> bool:
        return not any(self.diverged.values())


def record(name: str, overrides: Sequence[str], out_dir: Path) -> Path:
    """Run with ``overrides`` into out_dir / name; the log's path."""
    from mazebot_lab.firmware.__main__ import compose

    cfg = compose(overrides)
    run_dir = out_dir / name
    with contextlib.redirect_stdout(io.StringIO()):
        runner.run(cfg, run_dir, Path.cwd(), False)
    return run_dir / "run.mcap"


def check(name: str, log: Path) -> Conformance:
    diverged: dict[str, int] = {}
    ticks, outcome = 0, ""
    for implementation in IMPLEMENTATIONS:
        report = replay_log(log, (), implementation)
        diverged[implementation] = report.diverged_ticks
        ticks, outcome = report.ticks, report.recorded_outcome or "unknown"
    return Conformance(name, outcome, ticks, diverged)


def table(results: Sequence[Conformance]) -> str:
    width = max(len(r.name) for r in results)
    lines = [
        f"{'run':<{width}}  {'outcome':<15} {'ticks':>6}  "
        + "  ".join(f"{i + ' diverged':>17}" for i in IMPLEMENTATIONS)
    ]
    for r in results:
        lines.append(
            f"{r.name:<{width}}  {r.outcome:<15} {r.ticks:>6}  "
            + "  ".join(f"{r.diverged[i]:>17}" for i in IMPLEMENTATIONS)
        )
    total = sum(r.ticks for r in results)
    agreed = sum(r.agreed for r in results)
    lines.append(f"{agreed} of {len(results)} logs ({total} ticks) agree with both implementations")
    return "\n".join(lines)
