"""Where the host gets the robot's pose from: ``latest(t_s)``, the camera's newest reading.

A run on the robot (``backend=serial``) answers plan requests with the pose its pose source
reports: the real overhead camera (``camera.source=device:N`` or a video file), or, with the
robot simulated (the stand-in, simavr), the simulated camera watching the simulated world.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np

from mazebot_lab.config.schema import CameraConfig, RunConfig
from mazebot_lab.errors import BadInputError, ConfigError
from mazebot_lab.geometry import Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim.camera import CameraReading, observe


class PoseSource(Protocol):
    """The robot's pose as the host sees it."""

    def latest(self, t_s: float) -> CameraReading | None:
        """The newest reading taken since the previous call, or None when there is none."""
        ...

    def close(self) -> None:
        """Release what it holds (a camera); a second call does nothing."""
        ...


class SimulatedPoseSource:
    """The simulated camera on a simulated world: the true pose plus the camera's noise,
    one reading per camera period of the caller's clock (``sensors.camera``, truth mode).

    ``truth`` returns the world's current true pose; it may be called from another thread
    than the one stepping the world (the stand-in's), so it must return a snapshot.
    """

    def __init__(
        self,
        truth: Callable[[], Pose],
        cfg: CameraConfig,
        rng: np.random.Generator,
    ) -> None:
        if not cfg.rate_hz > 0:
            raise ConfigError(f"sensors.camera.rate_hz {cfg.rate_hz} must be positive")
        self._truth = truth
        self._cfg = cfg
        self._rng = rng
        self._period_s = 1.0 / cfg.rate_hz
        self._next_s: float | None = None

    def latest(self, t_s: float) -> CameraReading | None:
        if self._next_s is not None and t_s < self._next_s:
            return None
        if self._next_s is None:
            self._next_s = t_s
        while self._next_s <= t_s:
            self._next_s += self._period_s
        return observe(self._truth(), t_s, self._cfg, self._rng)

    def close(self) -> None:
        pass  # holds nothing


class RenderedPoseSource:
    """The simulated camera's rendered frames (``sensors.camera.mode=image``), found in a
    thread of their own as a real camera's are: a frame takes tens of ms to render and
    search, which the host's loop must not wait for. ``latest`` returns the pose of the
    newest frame not returned before, stamped with the caller's time, or None.

    ``interval_s`` is the wall-clock time between frames at most (the camera's period at
    the run's clock speed); slower when rendering takes longer.
    """

    def __init__(
        self,
        truth: Callable[[], Pose],
        see: Callable[[float, Pose], CameraReading | None],
        interval_s: float,
    ) -> None:
        self._truth = truth
        self._see = see
        self._interval_s = interval_s
        self._lock = threading.Lock()
        self._newest: CameraReading | None = None
        self._fresh = False
        self._stop = threading.Event()
        self.error: str | None = None
        self._thread = threading.Thread(target=self._run, name="camera frames", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            started = time.monotonic()
            try:
                reading = self._see(0.0, self._truth())
            except Exception as exc:  # reported by latest()
                self.error = f"{type(exc).__name__}: {exc}"
                return
            if reading is not None:
                with self._lock:
                    self._newest, self._fresh = reading, True
            self._stop.wait(max(0.0, self._interval_s - (time.monotonic() - started)))

    def latest(self, t_s: float) -> CameraReading | None:
        if self.error is not None:
            raise RuntimeError(f"the simulated camera failed: {self.error}")
        with self._lock:
            if not self._fresh or self._newest is None:
                return None
            self._fresh = False
            return CameraReading(t_s, self._newest.pose, self._newest.cell)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)


class PoseBoard:
    """A pose one thread publishes and another reads (the stand-in's world -> the host)."""

    def __init__(self, pose: Pose) -> None:
        self._lock = threading.Lock()
        self._pose = pose

    def publish(self, pose: Pose) -> None:
        with self._lock:
            self._pose = pose

    def read(self) -> Pose:
        with self._lock:
            return self._pose


def camera_pose_source(cfg: RunConfig, maze: Maze) -> PoseSource:
    """The real camera's pose source for ``camera.source`` (``device:N`` or a video file)."""
    source = cfg.camera.source
    if source == "sim":
        raise BadInputError(
            "backend=serial needs the robot's pose from the overhead camera: set "
            "camera.source=device:N (or a video file), or backend.standin=true to drive "
            "the simulated stand-in"
        )
    from mazebot_lab.camera.live import LivePoseSource  # OpenCV: only for a real camera

    pose_source: PoseSource = LivePoseSource.from_config(cfg, maze)
    return pose_source
