"""The console's state: the maze and task, the planners offered, the target the user picked,
and the run going in its worker thread. Checks every request before acting on it."""

from __future__ import annotations

import dataclasses
import threading
import traceback
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from mazebot_lab.config.build import one_line
from mazebot_lab.config.schema import PlannerConfig, PlannerName, RunConfig
from mazebot_lab.console.hub import Hub
from mazebot_lab.console.layout import maze_layout, sensor_layout, task_layout
from mazebot_lab.console.watcher import RunStopped, RunWatcher
from mazebot_lab.errors import BadInputError, ConfigError
from mazebot_lab.geometry import Cell
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import resolve_task
from mazebot_lab.maze.load import load_maze
from mazebot_lab.planning.select import PLANNER_NAMES
from mazebot_lab.runner import BAD_INPUT, result_line, run
from mazebot_lab.summary import Summary

BUILTIN_PLANNERS = tuple(n for n in PLANNER_NAMES if n != "student")
JOIN_TIMEOUT_S = 10.0  # at shutdown: the run stops at its next tick, then closes its log


class RequestError(BadInputError):
    """A request the console refuses: ``status`` is its HTTP status (4xx)."""

    def __init__(self, message: str, status: int = 422) -> None:
        super().__init__(message)
        self.status = status


@dataclass
class RunRecord:
    """A run started from the page."""

    number: int
    run_dir: Path
    planner: str
    speed: float | None
    outcome: str | None = None  # the summary's outcome once the run has ended
    reason: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "number": self.number,
            "run_dir": str(self.run_dir),
            "planner": self.planner,
            "outcome": self.outcome,
            "reason": self.reason,
        }


def planner_choices(cfg: RunConfig) -> dict[str, PlannerConfig]:
    """The planners the page offers: ``console.planners`` (built-in), then the student's
    routine when the overrides give one (``planner=student planner.entry=...``)."""
    choices: dict[str, PlannerConfig] = {}
    for name in cfg.console.planners:
        if name not in BUILTIN_PLANNERS:
            raise ConfigError(
                f"console.planners: {name!r} is not a built-in planner "
                f"({', '.join(BUILTIN_PLANNERS)}); a student's routine comes from "
                "planner=student planner.entry=PATH.py:function"
            )
        choices[name] = dataclasses.replace(cfg.planner, name=PlannerName(name), entry=None)
    if cfg.planner.name == "student":
        choices["student"] = cfg.planner
    if not choices:
        raise ConfigError("console.planners is empty and no planner.entry is given")
    return choices


class LabSession:
    """One console: its config, the page's target, the planners, and at most one run going."""

    def __init__(self, cfg: RunConfig, base_dir: Path, hub: Hub) -> None:
        if cfg.backend.name == "replay":
            raise ConfigError(
                "backend=replay replays a recorded log and takes no target: "
                "python -m mazebot_lab.replay RUN.mcap"
            )
        self.cfg = cfg
        self.base_dir = base_dir
        self.hub = hub
        self.maze = load_maze(cfg.maze, base_dir, cfg.camera)
        self.maze.validate()
        self.task = resolve_task(self.maze, cfg.maze, cfg.task)
        self.planners = planner_choices(cfg)
        for planner in self.planners.values():  # a student's entry that does not load fails now
            RoutePlanner(self.maze, planner, base_dir)
        self.default_planner = cfg.planner.name if cfg.planner.name in self.planners else None
        self.target: Cell = self.task.target
        self.runs: list[RunRecord] = []
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._watcher: RunWatcher | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None

    def state(self) -> dict[str, Any]:
        """All the page needs to draw itself, as JSON."""
        planners = [
            {"name": name, "label": name if p.entry is None else f"{name} ({p.entry})"}
            for name, p in self.planners.items()
        ]
        return {
            "maze": maze_layout(self.maze),
            "task": task_layout(self.task.start, self.task.heading, self.target),
            "sensors": sensor_layout(self.cfg.controller),
            "robot": {
                "length_m": self.cfg.robot.body_length_m,
                "width_m": self.cfg.robot.body_width_m,
            },
            "planners": planners,
            "default_planner": self.default_planner or next(iter(self.planners)),
            "running": self.running,
            "runs": [r.to_dict() for r in self.runs],
        }

    def set_target(self, cell: Cell) -> None:
        """The next run's target, and the running one's from its next plan request."""
        if not self.maze.contains(cell):
            raise RequestError(
                f"cell {list(cell)} is outside the {self.maze.width}x{self.maze.height} maze "
                f"(x in 0..{self.maze.width - 1}, y in 0..{self.maze.height - 1})"
            )
        if self.maze.shortest_path_length(self.task.start, cell) is None:
            raise RequestError(
                f"cell {list(cell)} cannot be reached from the start {list(self.task.start)}: "
                "partitions close it off"
            )
        with self._lock:
            self.target = cell
            if self._watcher is not None:
                self._watcher.pick_target(cell)
        self.hub.publish({"type": "target", "target": list(cell), "live": self.running})

    def set_speed(self, speed: float | None) -> None:
        with self._lock:
            if self._watcher is not None:
                self._watcher.set_speed(speed)

    def start(self, planner: str, speed: float | None) -> RunRecord:
        """Start a run from the task's start to the current target in a worker thread."""
        if planner not in self.planners:
            raise RequestError(
                f"planner {planner!r} is not offered here (offered: {', '.join(self.planners)})"
            )
        with self._lock:
            if self._thread is not None:
                raise RequestError(
                    f"run {self.runs[-1].number} is still going: wait for it to end", 409
                )
            record = RunRecord(len(self.runs) + 1, self._new_run_dir(), planner, speed)
            cfg = dataclasses.replace(
                self.cfg,
                planner=self.planners[planner],
                task=dataclasses.replace(
                    self.cfg.task,
                    start=list(self.task.start),
                    heading=self.task.heading,
                    target=list(self.target),
                ),
            )
            self._watcher = RunWatcher(self.hub.publish, speed)
            self.runs.append(record)
            self._thread = threading.Thread(
                target=self._work, args=(record, cfg, self._watcher), name="console-run"
            )
            self.hub.publish({"type": "start", "run": record.to_dict(), "target": cfg.task.target})
            self._thread.start()
        return record

    def _new_run_dir(self) -> Path:
        runs_dir = Path(self.cfg.console.runs_dir)
        if not runs_dir.is_absolute():
            runs_dir = self.base_dir / runs_dir
        now = datetime.now()
        return runs_dir / f"{now:%Y-%m-%d}" / f"{now:%H-%M-%S-%f}_{self.maze.name}"

    def _work(self, record: RunRecord, cfg: RunConfig, watcher: RunWatcher) -> None:
        try:
            summary = run(cfg, record.run_dir, self.base_dir, show_maze=False, observer=watcher)
            record.outcome, record.reason = summary.outcome, summary.reason
            print(result_line(summary, record.run_dir), flush=True)
        except RunStopped:  # as a run stopped by a signal: its log closed, no summary
            record.outcome, record.reason = "interrupted", "the console shut down"
        except BAD_INPUT as exc:
            record.outcome, record.reason = "error", one_line(exc)
            Summary(outcome="error", error=record.reason).write(record.run_dir)
        except Exception as exc:  # a fault in the run must not take the console down
            record.outcome, record.reason = "error", f"internal {type(exc).__name__}: {exc}"
            Summary(outcome="error", error=record.reason).write(record.run_dir)
            (record.run_dir / "error.txt").write_text(traceback.format_exc())
        finally:
            with self._lock:
                self._thread, self._watcher = None, None
            self.hub.publish({"type": "done", "run": record.to_dict()})

    def run_dir(self, number: int) -> Path:
        """The directory of a run this console started and that has ended."""
        if not 1 <= number <= len(self.runs):
            raise RequestError(f"no run {number} (runs: 1..{len(self.runs)})", 404)
        record = self.runs[number - 1]
        if record.outcome is None:
            raise RequestError(f"run {number} is still going", 409)
        return record.run_dir

    def shutdown(self) -> None:
        """Stop the run going (it ends at its next tick and closes its log)."""
        with self._lock:
            thread, watcher = self._thread, self._watcher
        if watcher is not None:
            watcher.stop()
        if thread is not None:
            thread.join(JOIN_TIMEOUT_S)
