"""The console's view of a run: each control tick to the page, paced, and the user's new target
back to the host. Called by the simulation loop (``drive_sim``'s observer) in the run's thread.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from mazebot_lab.backends.sim import TickView
from mazebot_lab.console.hub import Message
from mazebot_lab.geometry import Cell


class RunStopped(Exception):
    """The console is shutting down: the run ends at this tick."""


class RunWatcher:
    """Publishes one message per control tick and paces the run to ``speed`` times real time
    (None: as fast as it computes). Thread-safe: the server sets the target and the speed."""

    def __init__(self, publish: Callable[[Message], None], speed: float | None) -> None:
        self._publish = publish
        self._lock = threading.Lock()
        self._picked: Cell | None = None
        self._speed = speed
        self._anchor: tuple[float, float] | None = None  # (sim s, wall s) pacing starts from
        self._stop = threading.Event()
        self._plan_id: int | None = None
        self._target: Cell | None = None
        self._collisions = 0

    def pick_target(self, cell: Cell) -> None:
        """The host replans to ``cell`` at the robot's next plan request."""
        with self._lock:
            self._picked = cell

    def set_speed(self, speed: float | None) -> None:
        with self._lock:
            self._speed = speed
            self._anchor = None  # pace from now on at the new speed

    def stop(self) -> None:
        self._stop.set()

    def __call__(self, view: TickView) -> Cell | None:
        if self._stop.is_set():
            raise RunStopped("the console is shutting down")
        self._pace(view.t_s)
        self._publish(self._message(view))
        with self._lock:
            picked, self._picked = self._picked, None
        return picked

    def _pace(self, t_s: float) -> None:
        with self._lock:
            speed = self._speed
            if self._anchor is None:
                self._anchor = (t_s, time.perf_counter())
            sim0_s, wall0_s = self._anchor
        if speed is None:
            return
        delay_s = (t_s - sim0_s) / speed - (time.perf_counter() - wall0_s)
        if delay_s > 0:
            self._stop.wait(delay_s)  # a shutdown does not wait for the tick

    def _message(self, view: TickView) -> Message:
        events: list[dict[str, Any]] = [
            {"type": e.type, "detail": e.detail} for e in view.output.events
        ]
        message: Message = {
            "type": "tick",
            "t_s": round(view.t_s, 3),
            "pose": {
                "x_m": round(view.pose.x_m, 4),
                "y_m": round(view.pose.y_m, 4),
                "theta_rad": round(view.pose.theta_rad, 4),
            },
            "cell": list(view.cell),
            "td_us": list(view.frame.td_us),
            "mag_uT": [round(v, 1) for v in view.frame.mag_uT],
            "operation": view.output.operation,
            "decision": view.output.decision,
            "target": list(view.target),
        }
        if view.plan.plan_id != self._plan_id:
            kind = "plan" if self._plan_id is None else "replan"
            self._plan_id = view.plan.plan_id
            message["plan"] = [list(c) for c in view.plan.route.cells]
            events.append({"type": kind, "detail": view.plan.reason})
        if self._target is not None and view.target != self._target:
            events.append({"type": "target_changed", "detail": str(list(view.target))})
        self._target = view.target
        if view.collisions > self._collisions:
            self._collisions = view.collisions
            events.append({"type": "collision", "detail": f"{view.collisions} so far"})
        for event in events:
            event["t_s"] = message["t_s"]
        message["events"] = events
        return message
