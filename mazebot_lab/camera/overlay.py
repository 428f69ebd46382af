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
OUTLINE, WALL, ROBOT, DOUBT = (0, 200, 255), (0, 220, 0), (255, 80, 0), (0, 0, 255)  # BGR
DOUBTFUL = (0.75, 1.33)  # slot scores this near the threshold (1) are drawn in red


def _px(found: Extraction, xy: list[tuple[float, float]], z_m: float) -> npt.NDArray[np.int32]:
    pts = np.array([[x, y, z_m] for x, y in xy])
    return np.round(project(found.pose, found.intrinsics, pts)).astype(np.int32)


def draw(gray: Gray, found: Extraction) -> Colour:
    """A colour copy of the frame with the outline, every wall found (green; red where the
    slot's score was near the threshold, wall or not) and the robot's pose."""
    out = np.asarray(cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR), dtype=np.uint8)
    cv2.polylines(out, [np.round(found.corners_px).astype(np.int32)], True, OUTLINE, 2, cv2.LINE_AA)
    h_score, v_score = found.slot_ratio
    slots = [
        (((x * CELL_M, j * CELL_M), ((x + 1) * CELL_M, j * CELL_M)), h_score[j, x])
        for j, x in np.ndindex(h_score.shape)
    ] + [
        (((i * CELL_M, y * CELL_M), (i * CELL_M, (y + 1) * CELL_M)), v_score[y, i])
        for y, i in np.ndindex(v_score.shape)
    ]
    for ends, score in slots:
        doubtful = DOUBTFUL[0] < score < DOUBTFUL[1]  # NaN (under the robot): open, no doubt
        if score > 1 or doubtful:
            a, b = _px(found, list(ends), WALL_HEIGHT_M)
            cv2.line(out, tuple(a), tuple(b), DOUBT if doubtful else WALL, 2, cv2.LINE_AA)
    if found.robot is not None:
        r = found.robot
        tip = (r.x_m + 0.08 * math.cos(r.theta_rad), r.y_m + 0.08 * math.sin(r.theta_rad))
        a, b = _px(found, [(r.x_m, r.y_m), tip], ROBOT_HEIGHT_M)
        cv2.arrowedLine(out, tuple(a), tuple(b), ROBOT, 2, cv2.LINE_AA, tipLength=0.3)
        cv2.circle(out, tuple(a), 4, ROBOT, -1, cv2.LINE_AA)
    return out
