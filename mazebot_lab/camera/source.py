"""Frames from a real camera or a recording: ``device:N`` or a video file (cv2.VideoCapture)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.errors import BadInputError

Gray = npt.NDArray[np.uint8]


def open_source(spec: str) -> cv2.VideoCapture:
    """``device:N`` (the N-th camera) or the path of a video file, opened."""
    # The capture back ends log their attempts; a failure is reported once, below.
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
    if spec.startswith("device:"):
        try:
            index = int(spec.removeprefix("device:"))
        except ValueError:
            raise BadInputError(f"camera.source {spec!r} is not device:N (N a number)") from None
        capture = cv2.VideoCapture(index)
        what = f"camera device {index}"
    elif spec == "sim":
        raise BadInputError("camera.source 'sim' has no frames to read: give device:N or a file")
    else:
        if not Path(spec).is_file():
            raise BadInputError(f"camera.source {spec!r}: no such video file (or device:N)")
        capture = cv2.VideoCapture(spec)
        what = f"video file '{spec}'"
    if not capture.isOpened():
        raise BadInputError(f"camera.source {spec!r}: OpenCV cannot open the {what}")
    return capture


def frames(spec: str, limit: int | None = None) -> Iterator[Gray]:
    """Grey frames from ``spec`` until it ends (or ``limit`` frames)."""
    capture = open_source(spec)
    try:
        count = 0
        while limit is None or count < limit:
            ok, frame = capture.read()
            if not ok:
                return
            count += 1
            gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
            yield np.asarray(gray, dtype=np.uint8)
    finally:
        capture.release()
