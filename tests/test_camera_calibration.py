"""Calibration from rendered chessboard photos gives back the lens they were rendered with."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt
import pytest

from mazebot_lab.camera import calibration
from mazebot_lab.camera.pinhole import CameraPose, Intrinsics, ideal_to_plane
from mazebot_lab.errors import BadInputError

COLS, ROWS, SQUARE_M = 9, 6, 0.025
LENS = Intrinsics(
    np.array([[600.0, 0.0, 322.0], [0.0, 600.0, 236.0], [0.0, 0.0, 1.0]]),
    np.array([-0.08, 0.02, 0.0, 0.0, 0.0]),
    640,
    480,
)


def board_photo(rvec: tuple[float, float, float], distance_m: float) -> npt.NDArray[np.uint8]:
    """A photo of a board (inner corners from (0, 0)) seen through LENS from ``distance_m``."""
    rotation, _ = cv2.Rodrigues(np.array(rvec))
    centre = np.array([(COLS - 1) * SQUARE_M / 2, (ROWS - 1) * SQUARE_M / 2, 0.0])
    translation = np.array([0.0, 0.0, distance_m]) - rotation @ centre
    pose = CameraPose(np.asarray(rotation), translation)
    u, v = np.meshgrid(np.arange(LENS.width_px) + 0.0, np.arange(LENS.height_px) + 0.0)
    ideal = LENS.undistort(np.column_stack([u.ravel(), v.ravel()]))
    xy = ideal_to_plane(pose, LENS, ideal, 0.0) / SQUARE_M + 1  # squares from the board's edge
    inside = (xy[:, 0] >= 0) & (xy[:, 0] < COLS + 1) & (xy[:, 1] >= 0) & (xy[:, 1] < ROWS + 1)
    dark = (np.floor(xy[:, 0]) + np.floor(xy[:, 1])) % 2 == 0
    grey = np.where(inside & dark, 30, 220).astype(np.uint8).reshape(u.shape)
    return np.asarray(cv2.GaussianBlur(grey, (0, 0), 0.7), dtype=np.uint8)


def test_the_lens_comes_back_from_eight_rendered_boards(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    photos = [
        board_photo(tuple(rng.uniform(-0.4, 0.4, 3)), rng.uniform(0.35, 0.5)) for _ in range(8)
    ]
    result = calibration.calibrate(photos, (COLS, ROWS), SQUARE_M)
    assert result.views == 8
    assert result.rms_px < 0.5
    found = result.intrinsics
    assert found.matrix[0, 0] == pytest.approx(600, rel=0.02)
    assert found.matrix[1, 1] == pytest.approx(600, rel=0.02)
    assert found.matrix[0, 2] == pytest.approx(322, abs=6)
    assert found.distortion[0] == pytest.approx(-0.08, abs=0.03)
    path = tmp_path / "cal.json"
    calibration.save(result, path)
    again = calibration.load(path)
    assert np.allclose(again.matrix, found.matrix) and again.width_px == 640


def test_photos_without_a_board_are_an_error_saying_how_many_were_found() -> None:
    blank = np.full((480, 640), 128, np.uint8)
    with pytest.raises(BadInputError, match=r"found in 0 of 3 photos"):
        calibration.calibrate([blank] * 3, (COLS, ROWS), SQUARE_M)
