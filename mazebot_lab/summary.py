"""summary.json: what a run did, in the fields DESIGN section 3 fixes (extended, never renamed)."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

SUMMARY_FILE = "summary.json"
OUTCOMES = (
    "reached_target",
    "collision",
    "front_stop",
    "timeout",
    "lost",
    "invalid_plan",
    "planned",
    "disconnected",  # backend=serial: the robot's port went away mid-run
    "link_silent",  # backend=serial: no word from the robot, or its watchdog stopped it
    "robot_reset",  # backend=serial: the robot restarted more often than allowed
    "interrupted",  # stopped by SIGINT or SIGTERM; sim_time_s and frames say how far it got
    "error",  # a sweep job with bad input or an internal fault (see `error`)
    "unknown",  # a replayed log that does not record how its run ended (truncated)
)


@dataclass
class Summary:
    outcome: str
    reached_target: bool = False
    collisions: int = 0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    start: list[int] | None = None
    heading: str | None = None
    target: list[int] | None = None
    planned_cells: list[list[int]] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    final_cell: list[int] | None = None
    replans: int = 0
    frames: int = 0
    # extensions
    maze: str = ""
    seed: int = 0
    planner: str = ""
    backend: str = ""
    controller: str = ""  # controller.name, and the implementation that ran it
    implementation: str = ""
    shortest_path_cells: int | None = None
    # simulation: border detections; those matching no true crossing (false) and the true
    # crossings no detection matched (missed), as the run report matches them
    border_detections: int | None = None
    false_borders: int | None = None
    missed_borders: int | None = None
    # simulation: the plan requests sent, and the smallest share of the body that was in the
    # new cell when one went out (ground truth; the paper: "more than 50 %")
    plan_requests: int | None = None
    plan_request_min_body_fraction: float | None = None
    reason: str | None = None  # why a plan was invalid
    error: str | None = None  # bad input or internal fault in a sweep job
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome {self.outcome!r} is not one of {OUTCOMES}")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def write(self, run_dir: Path) -> Path:
        run_dir.mkdir(parents=True, exist_ok=True)
        path = run_dir / SUMMARY_FILE
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return path
