"""The simulated overhead camera in image mode: render the frame, take the pose from it.

The host learns the camera's pose from the first frame (the whole extraction, as for a
photo) and then finds the marker in each frame near where it last saw it, so a closed
loop runs through the same pipeline a real camera feeds.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import Pose, nearest_cell
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim.camera import CameraReading

if TYPE_CHECKING:
    from mazebot_lab.camera.marker import MarkerLocator
    from mazebot_lab.logs.recorder import Recorder

JPEG_QUALITY = 90  # of the frames logged (sensors.camera.image_log_hz)


class ImageCamera:
    """Frames of the simulated kit, and the robot's pose as the host finds it in them."""

    def __init__(self, maze: Maze, cfg: RunConfig, rng: np.random.Generator):
        # OpenCV is loaded only for runs that use it (a truth-mode sweep starts faster).
        from mazebot_lab.camera import calibration
        from mazebot_lab.camera.render import KitRenderer, maze_size_m

        if cfg.camera.source != "sim":
            raise ConfigError(
                f"camera.source={cfg.camera.source!r} is a real camera; a simulated run renders "
                "its frames (camera.source=sim); read a real one with python -m "
                "mazebot_lab.camera watch"
            )
        body = cfg.robot
        self._height_m = body.body_height_m
        self._renderer = KitRenderer(
            maze, cfg.camera, (body.body_length_m, body.body_width_m, body.body_height_m)
        )
        # What the host assumes about the lens: a calibration file, else the config's values.
        self._lens = (
            self._renderer.intrinsics
            if cfg.camera.calibration is None
            else calibration.load(Path(cfg.camera.calibration))
        )
        self._rng = rng
        self._area_m = (0.0, 0.0, *maze_size_m(maze))
        self._locator: MarkerLocator | None = None
        self._last: Pose | None = None
        self.frames = 0
        self._frame: npt.NDArray[np.uint8] | None = None
        log_hz, rate_hz = cfg.sensors.camera.image_log_hz, cfg.sensors.camera.rate_hz
        if log_hz > rate_hz:
            raise ConfigError(
                f"sensors.camera.image_log_hz={log_hz:g} is above the camera's frame rate "
                f"(sensors.camera.rate_hz={rate_hz:g})"
            )
        self._log_period_s = 1.0 / log_hz if log_hz > 0 else None
        self._next_log_s = 0.0
        self.frames_logged = 0

    def see(self, t_s: float, truth: Pose) -> CameraReading | None:
        """The pose found in a frame of the robot at ``truth``; None when it is not found."""
        frame = self._renderer.render(truth, self._rng)
        self._frame = frame
        self.frames += 1
        if self._locator is None:
            from mazebot_lab.camera.extract import extract
            from mazebot_lab.camera.marker import MarkerLocator

            found = extract(frame, self._lens, robot_height_m=self._height_m)
            self._locator = MarkerLocator(
                found.pose, found.intrinsics, self._height_m, self._area_m
            )
            pose = found.robot
        else:
            fix = self._locator.locate(frame, self._last)
            pose = None if fix is None else fix.pose
        if pose is None:
            return None
        self._last = pose
        return CameraReading(t_s, pose, nearest_cell(pose.x_m, pose.y_m))

    def log_frame(self, t_s: float, recorder: Recorder) -> None:
        """The frame ``see`` rendered last (taken at ``t_s``) into the log as JPEG with the
        lens, when one is due: at the first frame at or after each 1 / image_log_hz."""
        if self._log_period_s is None or self._frame is None or t_s + 1e-9 < self._next_log_s:
            return
        import cv2

        ok, jpeg = cv2.imencode(".jpg", self._frame, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if not ok:  # OpenCV encodes any 8-bit grey frame; this would be a broken install
            raise RuntimeError("OpenCV could not encode a camera frame as JPEG")
        lens = self._renderer.intrinsics
        recorder.write_camera_image(
            round(t_s * 1e9),
            jpeg.tobytes(),
            (lens.width_px, lens.height_px),
            lens.matrix.tolist(),
            lens.distortion.tolist(),
        )
        self.frames_logged += 1
        period = self._log_period_s
        self._next_log_s = (math.floor(t_s / period + 1e-6) + 1) * period


def image_camera(maze: Maze, cfg: RunConfig, rng: np.random.Generator) -> ImageCamera | None:
    """The image-mode camera when ``sensors.camera.mode=image``; None for the truth mode."""
    if cfg.sensors.camera.mode != "image":
        if cfg.sensors.camera.image_log_hz > 0:
            raise ConfigError(
                f"sensors.camera.image_log_hz={cfg.sensors.camera.image_log_hz:g} logs the "
                "camera's frames, which only sensors.camera.mode=image renders"
            )
        return None
    return ImageCamera(maze, cfg, rng)
