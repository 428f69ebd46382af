"""The robot's pose from a real camera (``camera.source=device:N``) or a recording of one.

A reader thread keeps only the newest frame, so the caller never waits on the camera and
never works through a backlog. The first frame in which the maze is found places the camera
(the whole extraction, as for a photo); after that each new frame's marker is searched near
the last pose, as in the simulator's image mode.

A video file plays at its own frame rate (as a camera would deliver it) unless
``pace=False``, when the reader still keeps only the newest frame but reads as fast as it can.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera import calibration, source
from mazebot_lab.camera.extract import ROBOT_HEIGHT_M, ExtractionError, extract
from mazebot_lab.camera.marker import MarkerLocator
from mazebot_lab.camera.pinhole import Intrinsics
from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import CELL_M, Pose, nearest_cell
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim.camera import CameraReading

if TYPE_CHECKING:
    from mazebot_lab.config.schema import RunConfig

Gray = npt.NDArray[np.uint8]

FIRST_FRAME_TIMEOUT_S = 5.0  # a camera that has sent nothing by then is reported
JOIN_TIMEOUT_S = 2.0
DEVICE_MISSES = 20  # failed reads in a row after which a camera counts as gone
DEVICE_RETRY_S = 0.05


class LivePoseSource:
    """The robot's pose in the maze frame from the newest frame of a camera or video file.

    ``latest(t_s)`` returns the pose found in a frame not seen by an earlier call, stamped
    ``t_s`` (the caller's clock), or None: no new frame yet, the maze not yet found, or the
    marker not seen in it. It never blocks on the camera. Bad input raises a one-line
    ``BadInputError``: a source that cannot be opened, one that gives no frame, frames in
    which no maze is found for ``maze_timeout_s``, or a maze of another size than ``maze``.
    """

    def __init__(
        self,
        spec: str,
        intrinsics: Intrinsics | None = None,
        *,
        robot_height_m: float = ROBOT_HEIGHT_M,
        maze: Maze | None = None,
        pace: bool = True,
        maze_timeout_s: float = 5.0,
        first_frame_timeout_s: float = FIRST_FRAME_TIMEOUT_S,
    ):
        self.spec = spec
        self._intrinsics = intrinsics or Intrinsics.from_config(OverheadCameraConfig())
        self._height_m = robot_height_m
        self._expected = maze
        self._maze_timeout_s = maze_timeout_s
        self._first_frame_timeout_s = first_frame_timeout_s
        self._capture = source.open_source(spec)
        self._is_file = not spec.startswith("device:")
        fps = float(self._capture.get(cv2.CAP_PROP_FPS) or 0.0)
        self._period_s = 1.0 / fps if pace and self._is_file and 0 < fps < 1000 else 0.0
        self._lock = threading.Lock()
        self._frame: Gray | None = None
        self._index = -1  # of the newest frame read
        self._taken = -1  # of the newest frame latest() has looked at
        self._ended = False
        self._stop = threading.Event()
        self._opened_s = time.monotonic()
        self._first_seen_s: float | None = None
        self._last_error: str | None = None
        self._locator: MarkerLocator | None = None
        self._last: Pose | None = None
        self.maze: Maze | None = None  # the maze found in the first good frame
        self.frame_index = -1  # of the frame the last reading came from
        self._thread = threading.Thread(target=self._read, name=f"camera {spec}", daemon=True)
        self._thread.start()

    @classmethod
    def from_config(cls, cfg: RunConfig, maze: Maze | None = None) -> LivePoseSource:
        """From ``camera.source``, ``camera.calibration`` (else the camera config's lens) and
        the robot's body height."""
        lens = (
            Intrinsics.from_config(cfg.camera)
            if cfg.camera.calibration is None
            else calibration.load(Path(cfg.camera.calibration))
        )
        return cls(cfg.camera.source, lens, robot_height_m=cfg.robot.body_height_m, maze=maze)

    # ------------------------------------------------------------------ reader thread

    def _read(self) -> None:
        start = time.monotonic()
        count = 0
        misses = 0
        try:
            while not self._stop.is_set():
                ok, frame = self._capture.read()
                if not ok or frame is None:
                    # A file has ended; a camera may drop a frame (or a few while it starts).
                    misses += 1
                    if self._is_file or misses > DEVICE_MISSES:
                        break
                    self._stop.wait(DEVICE_RETRY_S)
                    continue
                misses = 0
                gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
                with self._lock:
                    self._frame = np.asarray(gray, dtype=np.uint8)
                    self._index = count
                count += 1
                if self._period_s > 0:
                    # A file plays at its frame rate: the next frame is not due before then.
                    self._stop.wait(max(0.0, start + count * self._period_s - time.monotonic()))
        finally:
            with self._lock:
                self._ended = True

    # ------------------------------------------------------------------ the caller's side

    @property
    def ended(self) -> bool:
        """The source has no more frames (a file's end, a camera unplugged, or closed)."""
        with self._lock:
            return self._ended

    @property
    def frames_read(self) -> int:
        with self._lock:
            return self._index + 1

    def _newest(self) -> tuple[Gray | None, int, bool]:
        with self._lock:
            return self._frame, self._index, self._ended

    def latest(self, t_s: float) -> CameraReading | None:
        """The robot's pose in the newest frame, if that frame is new (see the class)."""
        frame, index, ended = self._newest()
        now = time.monotonic()
        if frame is None:
            if ended:
                raise BadInputError(f"camera.source {self.spec!r} gave no frame")
            if now - self._opened_s > self._first_frame_timeout_s:
                raise BadInputError(
                    f"camera.source {self.spec!r} gave no frame in "
                    f"{self._first_frame_timeout_s:g} s"
                )
            return None
        if index == self._taken:
            return None
        self._taken = index
        if self._first_seen_s is None:
            self._first_seen_s = now
        pose = self._pose(frame, now, ended)
        if pose is None:
            return None
        self._last = pose
        self.frame_index = index
        return CameraReading(t_s, pose, nearest_cell(pose.x_m, pose.y_m))

    def _pose(self, frame: Gray, now: float, ended: bool) -> Pose | None:
        if self._locator is not None:
            fix = self._locator.locate(frame, self._last)
            return None if fix is None else fix.pose
        try:
            found = extract(frame, self._intrinsics, robot_height_m=self._height_m)
        except ExtractionError as err:
            # Someone's hand or the robot being set down: the next frames are tried too.
            self._last_error = str(err)
            assert self._first_seen_s is not None
            if ended or now - self._first_seen_s > self._maze_timeout_s:
                raise BadInputError(
                    f"camera.source {self.spec!r}: no maze in its frames: {err}"
                ) from None
            return None
        maze = found.maze
        if self._expected is not None and (maze.width, maze.height) != (
            self._expected.width,
            self._expected.height,
        ):
            raise BadInputError(
                f"camera.source {self.spec!r} sees a {maze.width}x{maze.height} maze, "
                f"the run's maze is {self._expected.width}x{self._expected.height}"
            )
        self.maze = maze
        area = (0.0, 0.0, maze.width * CELL_M, maze.height * CELL_M)
        self._locator = MarkerLocator(found.pose, found.intrinsics, self._height_m, area)
        return found.robot

    def close(self) -> None:
        """Stop the reader and release the camera (a second call does nothing)."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(JOIN_TIMEOUT_S)
        if not self._thread.is_alive():
            self._capture.release()

    def __enter__(self) -> LivePoseSource:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
