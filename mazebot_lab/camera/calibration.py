"""The lens from photos of a chessboard (cv2.calibrateCamera), kept as a small JSON file."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.pinhole import Intrinsics
from mazebot_lab.errors import BadInputError

Gray = npt.NDArray[np.uint8]


@dataclass(frozen=True)
class Calibration:
    intrinsics: Intrinsics
    rms_px: float  # reprojection error over all the corners found
    views: int  # photos in which the board was found


def calibrate(
    images: Sequence[Gray], inner_corners: tuple[int, int], square_m: float
) -> Calibration:
    """Intrinsics and distortion from grey photos of a board with ``inner_corners`` (cols, rows)."""
    cols, rows = inner_corners
    board = np.zeros((cols * rows, 3), np.float32)
    board[:, :2] = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * square_m
    object_points, image_points = [], []
    size: tuple[int, int] | None = None
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3)
    for gray in images:
        if size is not None and (gray.shape[1], gray.shape[0]) != size:
            raise BadInputError(
                f"calibration photos differ in size: {gray.shape[1]}x{gray.shape[0]} "
                f"and {size[0]}x{size[1]}"
            )
        size = (gray.shape[1], gray.shape[0])
        found, corners = cv2.findChessboardCorners(gray, (cols, rows))
        if not found:
            continue
        corners = cv2.cornerSubPix(gray, corners, (5, 5), (-1, -1), criteria)
        object_points.append(board)
        image_points.append(corners)
    if size is None or len(image_points) < 3:
        raise BadInputError(
            f"a {cols}x{rows} chessboard was found in {len(image_points)} of {len(images)} "
            "photos; calibration needs at least 3"
        )
    rms, matrix, dist, _, _ = cv2.calibrateCamera(
        object_points, image_points, size, np.eye(3), np.zeros(5)
    )
    intrinsics = Intrinsics(
        np.asarray(matrix, np.float64), np.asarray(dist, np.float64).ravel()[:5], *size
    )
    return Calibration(intrinsics, float(rms), len(image_points))


def save(calibration: Calibration, path: Path) -> None:
    i = calibration.intrinsics
    data = {
        "width_px": i.width_px,
        "height_px": i.height_px,
        "matrix": i.matrix.tolist(),
        "distortion": i.distortion.tolist(),
        "rms_px": calibration.rms_px,
        "views": calibration.views,
    }
    path.write_text(json.dumps(data, indent=2) + "\n")


def load(path: Path) -> Intrinsics:
    try:
        data = json.loads(path.read_text())
        return Intrinsics(
            np.array(data["matrix"], dtype=np.float64).reshape(3, 3),
            np.array(data["distortion"], dtype=np.float64).reshape(5),
            int(data["width_px"]),
            int(data["height_px"]),
        )
    except FileNotFoundError:
        raise BadInputError(f"calibration file not found: '{path}'") from None
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise BadInputError(
            f"calibration file '{path}' is not one calibrate wrote: {err}"
        ) from None
