"""A maze read from an overhead photo of the kit (``maze=image maze.path=PHOTO``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.errors import MazeFormatError
from mazebot_lab.geometry import nearest_cell
from mazebot_lab.maze.model import Maze

IMAGE_EXTENSIONS = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"})


def maze_from_photo(data: bytes, path: Path, name: str, camera: OverheadCameraConfig) -> Maze:
    """The maze in the photo (the file's bytes, ``data``), its start the robot's cell when the
    robot is in view.

    The lens is ``camera``'s (the run's camera config).
    """
    # OpenCV is loaded only when a photo is read (maze files load without it).
    import cv2

    from mazebot_lab.camera.extract import extract
    from mazebot_lab.camera.pinhole import Intrinsics

    gray = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE)
    if gray is None:
        raise MazeFormatError(f"maze photo '{path}' is not an image OpenCV can read")
    found = extract(np.asarray(gray, np.uint8), Intrinsics.from_config(camera), name)
    if found.robot is None:
        return found.maze
    return dataclasses.replace(found.maze, start=nearest_cell(found.robot.x_m, found.robot.y_m))
