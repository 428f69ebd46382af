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
from functools import cache

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.pinhole import CameraPose, Intrinsics, plane_maps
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
MIN_SCORE = 0.42  # correlation of a marker found
MIN_LEAD = 1.25  # a match anywhere in the frame against the next best place's
TRACK_M = 0.04  # how far the robot may have gone from the pose a search starts from
TRACK_TURN_RAD = math.radians(25)
CANDIDATES = 4  # places the survey offers, best first
SURVEY_PX_M = 0.004  # the whole maze looked over at this resolution for a card


def _vertex(left: float, mid: float, right: float) -> float:
    """Where a parabola through three equally spaced scores peaks, from the middle one."""
    curve = left - 2 * mid + right
    return 0.0 if curve >= 0 else float(np.clip(0.5 * (left - right) / curve, -0.5, 0.5))


FINE = 4  # supersampling of the drawn pattern


@cache
def _pattern() -> Plane:
    """The pattern for a robot heading east (image right = +x, down = -y), FINE x sampled."""
    n = round(PATCH_M / PX_M) * FINE
    k = (np.arange(n) + 0.5) / n * PATCH_M - PATCH_M / 2
    fwd, left = np.meshgrid(k, -k)  # robot frame
    out = np.full(fwd.shape, BODY_ALBEDO)
    out[(np.abs(fwd) < CARD_M / 2) & (np.abs(left) < CARD_M / 2)] = CARD_ALBEDO
    cell = MARKER_M / MARKER_CELLS
    row = np.floor((MARKER_M / 2 - fwd) / cell).astype(int)
    col = np.floor((MARKER_M / 2 - left) / cell).astype(int)
    inside = (row >= 0) & (row < MARKER_CELLS) & (col >= 0) & (col < MARKER_CELLS)
    ink = np.zeros_like(inside)
    ink[inside] = marker_bits()[row[inside], col[inside]]
    out[ink] = INK_ALBEDO
    return np.asarray(out, dtype=np.float32)


@cache
def _patches(sigma_px: float) -> tuple[Plane, ...]:
    """The pattern at every STEP_RAD of heading, blurred by ``sigma_px`` (one sigma)."""
    base = _pattern()
    n = base.shape[0]
    centre = ((n - 1) / 2, (n - 1) / 2)
    out = []
    for theta in np.arange(0, 2 * math.pi - 1e-9, STEP_RAD):
        # Counter-clockwise on the ground is counter-clockwise on the page here too.
        turn = cv2.getRotationMatrix2D(centre, math.degrees(theta), 1.0)
        turned = cv2.warpAffine(base, turn, (n, n), flags=cv2.INTER_LINEAR, borderValue=BODY_ALBEDO)
        small = cv2.resize(turned, (n // FINE, n // FINE), interpolation=cv2.INTER_AREA)
        out.append(np.asarray(cv2.GaussianBlur(small, (0, 0), sigma_px), dtype=np.float32))
    return tuple(out)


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
        self._survey: tuple[Plane, Plane] | None = None
        self.intrinsics = intrinsics
        self.height_m = height_m
        # The patterns as the camera sees them: blurred over a pixel's footprint and the
        # lens's blur (about 0.65 of the footprint, one sigma).
        footprint_m = (pose.centre_m[2] - height_m) / intrinsics.matrix[0, 0]
        sigma_px = float(np.clip(0.65 * footprint_m / PX_M, 0.3, 10.0))
        self._patches = _patches(round(sigma_px, 1))  # heading = index * STEP_RAD
        # The pattern at every heading at once, at the survey's resolution.
        side = round(PATCH_M / SURVEY_PX_M) | 1
        mean_patch = np.mean(self._patches, axis=0)
        self._round_patch = np.asarray(
            cv2.resize(mean_patch, (side, side), interpolation=cv2.INTER_AREA), dtype=np.float32
        )

    def _view(self, gray: Gray, centre_xy: tuple[float, float], half_m: float) -> Plane:
        """The frame resampled on the marker's plane around ``centre_xy`` (rows = -y)."""
        n = 2 * round(half_m / PX_M) + 1
        corner = (centre_xy[0] - (n // 2) * PX_M, centre_xy[1] + (n // 2) * PX_M)
        maps = plane_maps(self.pose, self.intrinsics, corner, PX_M, (n, n), self.height_m)
        view = cv2.remap(gray, maps[0], maps[1], cv2.INTER_CUBIC, borderValue=0)
        return np.asarray(view, dtype=np.float32)

    def _candidates(self, gray: Gray) -> list[tuple[float, float]]:
        """Where on the maze the pattern, averaged over all headings, matches best."""
        x0, y0, x1, y1 = self.area_m
        if self._survey is None:
            shape = (math.ceil((y1 - y0) / SURVEY_PX_M), math.ceil((x1 - x0) / SURVEY_PX_M))
            self._survey = plane_maps(
                self.pose, self.intrinsics, (x0, y1), SURVEY_PX_M, shape, self.height_m
            )
        view = np.asarray(
            cv2.remap(gray, self._survey[0], self._survey[1], cv2.INTER_LINEAR), dtype=np.float32
        )
        response = cv2.matchTemplate(view, self._round_patch, cv2.TM_CCOEFF_NORMED)
        half = self._round_patch.shape[0] // 2
        out = []
        for _ in range(CANDIDATES):
            _, peak, _, (u, v) = cv2.minMaxLoc(response)
            if peak <= 0:
                break
            out.append((x0 + (u + half) * SURVEY_PX_M, y1 - (v + half) * SURVEY_PX_M))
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
        fixes = sorted(
            (
                fix
                for centre in self._candidates(gray)
                if (fix := self._fit(gray, centre, all_thetas, 0.012, 0.0)) is not None
            ),
            key=lambda f: -f.score,
        )
        # Over a large maze a true match scores as low as 0.45 (a blurred, noisy 10 px
        # marker): it is taken when it stands out from the best of the other places.
        if not fixes or fixes[0].score < MIN_SCORE:
            return None
        if len(fixes) > 1 and fixes[0].score < MIN_LEAD * fixes[1].score:
            return None
        return fixes[0]
