"""The robot's pose from its ArUco marker, corrected for the marker's height above the floor.

The marker (DICT_4X4_50, id 0, 40 mm) is printed on a white card centred on the body's
top face, its top edge toward the robot's front. Over a large maze it is only 10-15 px
wide, too few for the detector to read its bits, but its candidate squares are still
found: each is looked at on the marker's own plane (the top face, z = body height), where
the known pattern of id 0 (blurred as the camera blurs it) is matched at 10 degree steps,
then 2 degree steps around the best, and the peak is interpolated in heading and place.
A frame with a pose to start from searches only near it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.pinhole import CameraPose, Intrinsics, project
from mazebot_lab.camera.scene import (
    INK_ALBEDO,
    MARKER_CELLS,
    MARKER_M,
    marker_bits,
)
from mazebot_lab.geometry import Pose

Array = npt.NDArray[np.float64]
Gray = npt.NDArray[np.uint8]
Plane = npt.NDArray[np.float32]

PX_M = 0.0015  # resolution of the views on the marker's plane
PATCH_M = 0.064  # the pattern matched: card and marker, within the top face at any angle
CARD_M = 0.052
BODY_ALBEDO, CARD_ALBEDO = 0.12, 0.9
COARSE_STEP_RAD = math.radians(10)
STEP_RAD = math.radians(2)  # the patterns are made at this step of heading
REFINE_STEPS = 5
MIN_SCORE = 0.5  # correlation of a marker found near its last place
MIN_FIRST_SCORE = 0.8  # and anywhere in the frame (a true match scores about 0.95)
TRACK_M = 0.04  # how far the robot may have gone from the pose a search starts from
TRACK_TURN_RAD = math.radians(25)
SURVEY_PX_M = 0.004  # the whole maze looked over at this resolution for a card


def _vertex(left: float, mid: float, right: float) -> float:
    """Where a parabola through three equally spaced scores peaks, from the middle one."""
    curve = left - 2 * mid + right
    return 0.0 if curve >= 0 else float(np.clip(0.5 * (left - right) / curve, -0.5, 0.5))


def _patch(theta_rad: float) -> Plane:
    """The pattern seen from above for a robot heading ``theta_rad`` (image rows = -y)."""
    n = round(PATCH_M / PX_M)
    fine = 4
    k = (np.arange(n * fine) + 0.5) / (n * fine) * PATCH_M - PATCH_M / 2
    x, y = np.meshgrid(k, -k)  # image right = +x, image down = -y
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    fwd, left = c * x + s * y, -s * x + c * y  # robot frame
    out = np.full(x.shape, BODY_ALBEDO)
    out[(np.abs(fwd) < CARD_M / 2) & (np.abs(left) < CARD_M / 2)] = CARD_ALBEDO
    cell = MARKER_M / MARKER_CELLS
    row = np.floor((MARKER_M / 2 - fwd) / cell).astype(int)
    col = np.floor((MARKER_M / 2 - left) / cell).astype(int)
    inside = (row >= 0) & (row < MARKER_CELLS) & (col >= 0) & (col < MARKER_CELLS)
    ink = np.zeros_like(inside)
    ink[inside] = marker_bits()[row[inside], col[inside]]
    out[ink] = INK_ALBEDO
    small = cv2.resize(out.astype(np.float32), (n, n), interpolation=cv2.INTER_AREA)
    return np.asarray(small, dtype=np.float32)


@dataclass(frozen=True)
class MarkerFix:
    pose: Pose  # the body's centre and heading
    score: float  # correlation with the pattern, 1 = exactly


class MarkerLocator:
    """Finds the robot's marker in frames from one camera whose pose is known."""

    def __init__(
        self,
        pose: CameraPose,
        intrinsics: Intrinsics,
        height_m: float,
        area_m: tuple[float, float, float, float],
    ):
        """``area_m``: x0, y0, x1, y1 of the part of the marker's plane the robot can be in."""
        self.pose = pose
        self.area_m = area_m
        self._survey: tuple[npt.NDArray[np.float32], Array, Array] | None = None
        self.intrinsics = intrinsics
        self.height_m = height_m
        # The patterns as the camera sees them: blurred over a pixel's footprint and the
        # lens's blur (about 0.65 of the footprint, one sigma).
        footprint_m = (pose.centre_m[2] - height_m) / intrinsics.matrix[0, 0]
        sigma_px = float(np.clip(0.65 * footprint_m / PX_M, 0.3, 10.0))
        self._patches = [
            np.asarray(cv2.GaussianBlur(_patch(a), (0, 0), sigma_px), dtype=np.float32)
            for a in np.arange(0, 2 * math.pi - 1e-9, STEP_RAD)
        ]  # theta = k * STEP_RAD
        # The pattern at every heading at once, at the survey's resolution.
        side = round(PATCH_M / SURVEY_PX_M) | 1
        mean_patch = np.mean(self._patches, axis=0)
        self._round_patch = np.asarray(
            cv2.resize(mean_patch, (side, side), interpolation=cv2.INTER_AREA), dtype=np.float32
        )

    def _view(self, gray: Gray, centre_xy: tuple[float, float], half_m: float) -> Plane:
        """The frame resampled on the marker's plane around ``centre_xy`` (rows = -y)."""
        n = 2 * round(half_m / PX_M) + 1
        k = (np.arange(n) - n // 2) * PX_M
        x, y = np.meshgrid(centre_xy[0] + k, centre_xy[1] - k)
        pts = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, self.height_m)])
        px = project(self.pose, self.intrinsics, pts).astype(np.float32).reshape(n, n, 2)
        view = cv2.remap(gray, px[..., 0], px[..., 1], cv2.INTER_LINEAR, borderValue=0)
        return np.asarray(view, dtype=np.float32)

    def _candidates(self, gray: Gray, count: int = 8) -> list[tuple[float, float]]:
        """Where on the maze the pattern, averaged over all headings, matches best."""
        if self._survey is None:
            x0, y0, x1, y1 = self.area_m
            k_x = np.arange(x0, x1, SURVEY_PX_M)
            k_y = np.arange(y1, y0, -SURVEY_PX_M)
            x, y = np.meshgrid(k_x, k_y)
            pts = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, self.height_m)])
            px = project(self.pose, self.intrinsics, pts).astype(np.float32)
            self._survey = (px.reshape(*x.shape, 2), k_x, k_y)
        maps, k_x, k_y = self._survey
        view = np.asarray(
            cv2.remap(gray, maps[..., 0], maps[..., 1], cv2.INTER_LINEAR), dtype=np.float32
        )
        response = cv2.matchTemplate(view, self._round_patch, cv2.TM_CCOEFF_NORMED)
        half = self._round_patch.shape[0] // 2
        out = []
        for _ in range(count):
            _, peak, _, (u, v) = cv2.minMaxLoc(response)
            if peak <= 0:
                break
            out.append((float(k_x[u + half]), float(k_y[v + half])))
            cv2.circle(response, (u, v), 2 * half, -1.0, -1)
        return out

    def _match(self, view: Plane, k: int) -> tuple[float, tuple[int, int], Plane]:
        result = np.asarray(
            cv2.matchTemplate(view, self._patches[k % len(self._patches)], cv2.TM_CCOEFF_NORMED),
            dtype=np.float32,
        )
        _, score, _, at = cv2.minMaxLoc(result)
        return float(score), (int(at[0]), int(at[1])), result

    def _fit(
        self,
        gray: Gray,
        centre_xy: tuple[float, float],
        thetas: Array,
        reach_m: float,
        min_score: float,
    ) -> MarkerFix | None:
        """The best pattern match near ``centre_xy`` from the headings given, refined.

        The headings are tried, then the fine steps around the best; the peak's heading and
        place are interpolated (a parabola through the neighbouring scores).
        """
        view = self._view(gray, centre_xy, PATCH_M / 2 + reach_m)
        n = len(self._patches)
        tried = {round(t / STEP_RAD) % n: self._match(view, round(t / STEP_RAD)) for t in thetas}
        best = max(tried, key=lambda k: tried[k][0])
        for k in range(best - REFINE_STEPS, best + REFINE_STEPS + 1):
            if k % n not in tried:
                tried[k % n] = self._match(view, k)
        best = max(tried, key=lambda k: tried[k][0])
        score, (u, v), result = tried[best]
        if score < min_score:
            return None
        lo, hi = tried[(best - 1) % n][0], tried[(best + 1) % n][0]
        theta = (best + _vertex(lo, score, hi)) * STEP_RAD
        du = dv = 0.0
        if 0 < u < result.shape[1] - 1:
            du = _vertex(float(result[v, u - 1]), score, float(result[v, u + 1]))
        if 0 < v < result.shape[0] - 1:
            dv = _vertex(float(result[v - 1, u]), score, float(result[v + 1, u]))
        half = (self._patches[0].shape[0] - 1) / 2
        size = view.shape[0]
        x = centre_xy[0] + (u + du + half - size // 2) * PX_M
        y = centre_xy[1] - (v + dv + half - size // 2) * PX_M
        return MarkerFix(Pose(float(x), float(y), math.remainder(theta, math.tau)), score)

    def locate(self, gray: Gray, near: Pose | None = None) -> MarkerFix | None:
        """The robot's pose, searched near ``near`` first, else over the whole frame."""
        if near is not None:
            thetas = near.theta_rad + np.arange(
                -TRACK_TURN_RAD, TRACK_TURN_RAD + 1e-9, COARSE_STEP_RAD
            )
            fix = self._fit(gray, (near.x_m, near.y_m), thetas, TRACK_M, MIN_SCORE)
            if fix is not None:
                return fix
        all_thetas = np.arange(0, 2 * math.pi - 1e-9, COARSE_STEP_RAD, dtype=np.float64)
        fixes = [
            fix
            for centre in self._candidates(gray)
            if (fix := self._fit(gray, centre, all_thetas, 0.012, MIN_FIRST_SCORE)) is not None
        ]
        return max(fixes, key=lambda f: f.score, default=None)
