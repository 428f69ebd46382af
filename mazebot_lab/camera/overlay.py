"""What the extractor found, drawn over the frame: outline, walls, robot (for setting up)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.extract import ROBOT_HEIGHT_M, Extraction
from mazebot_lab.camera.pinhole import project
from mazebot_lab.geometry import CELL_M, WALL_HEIGHT_M

Gray = npt.NDArray[np.uint8]
Colour = npt.NDArray[np.uint8]
OUTLINE, WALL, ROBOT = (0, 200, 255), (0, 220, 0), (255, 80, 0)  # BGR


def _px(found: Extraction, xy: list[tuple[float, float]], z_m: float) -> npt.NDArray[np.int32]:
    pts = np.array([[x, y, z_m] for x, y in xy])
    return np.round(project(found.pose, found.intrinsics, pts)).astype(np.int32)


def draw(gray: Gray, found: Extraction) -> Colour:
    """A colour copy of the frame with the outline, every wall found and the robot's pose."""
    out = np.asarray(cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR), dtype=np.uint8)
    cv2.polylines(out, [np.round(found.corners_px).astype(np.int32)], True, OUTLINE, 2, cv2.LINE_AA)
    maze = found.maze
    for j, x in zip(*np.nonzero(maze.h_walls), strict=True):
        a, b = _px(found, [(x * CELL_M, j * CELL_M), ((x + 1) * CELL_M, j * CELL_M)], WALL_HEIGHT_M)
        cv2.line(out, tuple(a), tuple(b), WALL, 2, cv2.LINE_AA)
    for y, i in zip(*np.nonzero(maze.v_walls), strict=True):
        a, b = _px(found, [(i * CELL_M, y * CELL_M), (i * CELL_M, (y + 1) * CELL_M)], WALL_HEIGHT_M)
        cv2.line(out, tuple(a), tuple(b), WALL, 2, cv2.LINE_AA)
    if found.robot is not None:
        r = found.robot
        tip = (r.x_m + 0.08 * math.cos(r.theta_rad), r.y_m + 0.08 * math.sin(r.theta_rad))
        a, b = _px(found, [(r.x_m, r.y_m), tip], ROBOT_HEIGHT_M)
        cv2.arrowedLine(out, tuple(a), tuple(b), ROBOT, 2, cv2.LINE_AA, tipLength=0.3)
        cv2.circle(out, tuple(a), 4, ROBOT, -1, cv2.LINE_AA)
    return out
