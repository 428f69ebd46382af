"""The maze and the robot from one overhead frame.

1. Outline: the wall tops are the brightest thin things in view; dividing the frame by
   its floor level (a grey opening wider than a wall, narrower than a cell) leaves them
   at 2-3 times the floor. The outer contour of the largest bright region, in ideal
   (distortion-free) pixels, gives four sides, each fitted as a line.
2. Grid size: on the wall-top plane every cell corner has a post, so the lattice lines
   of the right width and height are brighter than the lines midway between them.
3. Camera pose: the outline's corners are the outer faces of the corner partitions at the
   wall-top height (h = 0.100 m); with the lens known, solvePnP places the camera.
4. Slots: a partition's top is brighter than the wall-top plane 16 mm to either side of
   it. Where the robot's marker card hides the plane the slot is judged from the rest of
   it, and a slot hidden whole runs under the robot, so it is open.
5. The walls make a Maze, which validation checks to be closed (naming a bad cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.marker import MarkerLocator
from mazebot_lab.camera.pinhole import (
    CameraPose,
    Intrinsics,
    ideal_to_plane,
    project,
    project_ideal,
    smooth_maps,
)
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, WALL_HEIGHT_M, Pose
from mazebot_lab.maze.model import Maze

Array = npt.NDArray[np.float64]
Gray = npt.NDArray[np.uint8]

WALL_RATIO = 1.5  # a wall top against the floor level: 2-3; the floor 1
SLOT_RATIO = 1.35  # a partition's top against the plane beside it
SATURATED_RATIO = 1.12  # the same where the top is saturated
SIDES_RATIO = 1.1  # a partition's top against both sides (the near one its lit face)
SATURATED = 250  # grey level
CLEAR_RATIO = 1.6  # a slot's score beyond doubt
SIDE_M = 0.016  # where the plane beside a slot is sampled, from its centre line
ALONG_M = np.linspace(-0.05, 0.05, 7)  # samples along a slot's middle
ACROSS_M = (-0.002, 0.0, 0.002)
MAX_CELLS = 64
RECTIFIED_PX = 1024  # the outline's square for the lattice search
LATTICE_SHARE = 0.6
ASPECT_TOLERANCE = 0.2  # cells: how far the outline's shape may be off a grid's
ROBOT_HEIGHT_M = 0.083
CARD_M = 0.052 + 0.012  # the marker's white card and a margin
BODY_M = (0.110, 0.094)  # the body's top face, length and width


class ExtractionError(BadInputError):
    """A frame in which the maze (or part of it) is not found."""


@dataclass(frozen=True)
class Extraction:
    maze: Maze
    pose: CameraPose  # of the camera
    intrinsics: Intrinsics
    corners_px: Array  # the outline's SW, SE, NE, NW corners in image pixels
    robot: Pose | None
    slot_ratio: tuple[Array, Array]  # each slot's score (h, v): above 1 a wall; NaN hidden


def _sample(gray: Gray, px: Array) -> Array:
    """Bilinear grey levels at image points (N, 2); 0 outside the frame."""
    pts = px.astype(np.float32).reshape(1, -1, 2)
    out = cv2.remap(gray, pts[..., 0], pts[..., 1], cv2.INTER_LINEAR, borderValue=0)
    return np.asarray(out, dtype=np.float64).ravel()


def wall_mask(gray: Gray) -> npt.NDArray[np.uint8]:
    """255 where the frame is WALL_RATIO times brighter than the floor around it."""
    h, w = gray.shape
    small = cv2.resize(gray, (w // 4, h // 4), interpolation=cv2.INTER_AREA)
    k = max(5, round(min(h, w) / 40))
    floor_small = cv2.morphologyEx(small, cv2.MORPH_OPEN, np.ones((k, k), np.uint8))
    floor = cv2.resize(floor_small, (w, h), interpolation=cv2.INTER_LINEAR)
    level = cv2.multiply(floor, WALL_RATIO, dtype=cv2.CV_8U)
    mask = cv2.compare(gray, cv2.max(level, 12), cv2.CMP_GT)
    return np.asarray(mask, dtype=np.uint8)


def _fit_side(points: Array, a: Array, b: Array) -> tuple[Array, Array]:
    """A line (point, direction) through the contour points along the side a-b."""
    d = (b - a) / np.linalg.norm(b - a)
    rel = points - a
    t = rel @ d / np.linalg.norm(b - a)
    off = np.abs(rel @ np.array([-d[1], d[0]]))
    tol = max(3.0, 0.01 * float(np.linalg.norm(b - a)))
    pick = points[(t > 0.04) & (t < 0.96) & (off < tol)]
    if len(pick) < 10:
        raise ExtractionError("no maze found: a side of the outline has too few wall pixels")
    vx, vy, x0, y0 = cv2.fitLine(pick.astype(np.float32), cv2.DIST_HUBER, 0, 0.01, 0.01).ravel()
    return np.array([x0, y0], dtype=np.float64), np.array([vx, vy], dtype=np.float64)


def _meet(p: tuple[Array, Array], q: tuple[Array, Array]) -> Array:
    (a, u), (b, v) = p, q
    s = np.linalg.solve(np.column_stack([u, -v]), b - a)
    return np.asarray(a + s[0] * u, dtype=np.float64)


def find_outline(mask: Gray, intrinsics: Intrinsics) -> Array:
    """The outline's SW, SE, NE, NW corners (4, 2) in ideal pixels, from the wall-top mask."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        raise ExtractionError("no maze found: nothing in the frame looks like a white wall top")
    contour = max(contours, key=cv2.contourArea)
    area = cv2.contourArea(contour)
    if area < 0.02 * mask.size:
        raise ExtractionError(
            f"no maze found: the largest bright outline covers {100 * area / mask.size:.1f} % "
            "of the frame (a maze fills at least 2 %)"
        )
    points = intrinsics.undistort(contour.reshape(-1, 2).astype(np.float64))
    hull = cv2.convexHull(points.astype(np.float32))
    perimeter = cv2.arcLength(hull, True)
    # A sunlit patch or glare beside an outer wall can bulge the hull: coarser fits drop it.
    for share in (0.02, 0.04, 0.07):
        quad = cv2.approxPolyDP(hull, share * perimeter, True).reshape(-1, 2).astype(np.float64)
        if len(quad) <= 4:
            break
    if len(quad) != 4:
        raise ExtractionError(
            f"no maze found: the outline of the wall tops has {len(quad)} corners, not 4"
        )
    # Order: the side nearest the image's top edge is north.
    centre = quad.mean(axis=0)
    angle = np.arctan2(-(quad[:, 1] - centre[1]), quad[:, 0] - centre[0])
    quad = quad[np.argsort(angle)]  # counter-clockwise on the page, starting anywhere
    # SW is the corner below-left of the centre: the one at an angle nearest -3pi/4.
    start = int(np.argmin(np.abs(np.angle(np.exp(1j * (np.sort(angle) + 3 * math.pi / 4))))))
    quad = np.roll(quad, -start, axis=0)
    sides = [_fit_side(points, quad[k], quad[(k + 1) % 4]) for k in range(4)]
    return np.array([_meet(sides[k - 1], sides[k]) for k in range(4)])


def _homography(corners: Array) -> Array:
    unit = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float32)
    return np.asarray(cv2.getPerspectiveTransform(unit, corners.astype(np.float32)))


def _apply(h: Array, uv: Array) -> Array:
    p = np.column_stack([uv, np.ones(len(uv))]) @ h.T
    return np.asarray(p[:, :2] / p[:, 2:3], dtype=np.float64)


def _edge_m(n: int) -> float:
    """The outline's span for n cells: lattice lines plus a partition's outer half each side."""
    return n * CELL_M + PARTITION_THICKNESS_M


def _lattice_score(profile: Array, n: int) -> float:
    """How much brighter the n-cell lattice lines are than the lines midway between them.

    ``profile``: the wall-top mask averaged across the maze, along one axis of the outline
    (0 to 1 from its outer edge to the other).
    """
    if n == 1:  # no inner lines: as bright as the floor
        return 0.0
    lines = (PARTITION_THICKNESS_M / 2 + np.arange(n + 1, dtype=np.float64) * CELL_M) / _edge_m(n)
    mids = (lines[:-1] + lines[1:]) / 2
    at = (np.arange(len(profile)) + 0.5) / len(profile)
    # Inner lines only: the outer walls are always there and would favour small n.
    return float(np.interp(lines[1:-1], at, profile).mean() - np.interp(mids, at, profile).mean())


def grid_size(mask: Gray, intrinsics: Intrinsics, corners: Array) -> tuple[int, int]:
    """The maze's width and height in cells: the wall-top mask, the outline's corners."""
    h = _homography(corners)
    side_px = (
        float(
            min(np.linalg.norm(corners[1] - corners[0]), np.linalg.norm(corners[2] - corners[3]))
        ),
        float(
            min(np.linalg.norm(corners[3] - corners[0]), np.linalg.norm(corners[2] - corners[1]))
        ),
    )

    # The mask seen square-on: the outline's unit square at RECTIFIED_PX (rows north first).
    def to_px(cr: Array) -> Array:
        uv = np.column_stack([cr[:, 0] / RECTIFIED_PX, 1 - cr[:, 1] / RECTIFIED_PX])
        return intrinsics.distort(_apply(h, uv))

    maps = smooth_maps(to_px, (RECTIFIED_PX, RECTIFIED_PX))
    square = np.asarray(cv2.remap(mask, maps[0], maps[1], cv2.INTER_LINEAR), np.float64)
    inner = slice(RECTIFIED_PX // 50, RECTIFIED_PX - RECTIFIED_PX // 50)
    profiles = (square[inner].mean(axis=0), square[:, inner].mean(axis=1)[::-1])
    tops = [int(min(MAX_CELLS, side_px[axis] // 6)) for axis in (0, 1)]
    if min(tops) < 1:
        raise ExtractionError("no maze found: the outline is too small to hold a cell")
    scores = [
        np.array([_lattice_score(profiles[axis], n) for n in range(1, tops[axis] + 1)])
        for axis in (0, 1)
    ]
    # The lens known, the outline's homography gives its shape: width over height.
    m = np.linalg.solve(intrinsics.matrix, h)
    aspect = float(np.linalg.norm(m[:, 0]) / np.linalg.norm(m[:, 1]))
    pairs: dict[tuple[int, int], float] = {}
    for w in range(1, tops[0] + 1):
        fit = (_edge_m(w) / aspect - PARTITION_THICKNESS_M) / CELL_M
        n_h = round(fit)
        if 1 <= n_h <= tops[1] and abs(fit - n_h) < ASPECT_TOLERANCE:
            pairs[(w, n_h)] = float(scores[0][w - 1] + scores[1][n_h - 1])
    if not pairs:
        raise ExtractionError(
            f"no maze found: the outline's shape (width / height {aspect:.3f}) fits no grid"
        )
    # n / 3, n / 5, ... score about as high as n (a subset of its lines, its mid lines),
    # so the best pair's odd multiples that score nearly as high are candidates too;
    # 2 n scores about half as high (half its lines are mid lines of n).
    best = max(pairs, key=lambda p: pairs[p])
    odd_multiples = [
        (k * best[0], k * best[1])
        for k in range(3, tops[0] // best[0] + 1, 2)
        if pairs.get((k * best[0], k * best[1]), -math.inf) >= LATTICE_SHARE * pairs[best]
    ]
    return max(odd_multiples, default=best)


def camera_pose(corners: Array, width: int, height: int, intrinsics: Intrinsics) -> CameraPose:
    """The camera's pose from the outline's corners (ideal pixels) on the wall-top plane."""
    e = PARTITION_THICKNESS_M / 2
    x1, y1 = width * CELL_M + e, height * CELL_M + e
    world = np.array(
        [
            [-e, -e, WALL_HEIGHT_M],
            [x1, -e, WALL_HEIGHT_M],
            [x1, y1, WALL_HEIGHT_M],
            [-e, y1, WALL_HEIGHT_M],
        ]
    )
    ok, rvec, tvec = cv2.solvePnP(
        world, corners.astype(np.float64), intrinsics.matrix, None, flags=cv2.SOLVEPNP_SQPNP
    )
    if not ok:
        raise ExtractionError("no maze found: the outline's corners give no camera pose")
    return CameraPose.from_rvec(np.asarray(rvec, np.float64), np.asarray(tvec, np.float64))


def _slot_samples(width: int, height: int) -> tuple[list[Array], list[Array], list[Array]]:
    """For horizontal then vertical slots: centre-line points (S, A, 3, 2) and the two sides."""
    out_c, out_a, out_b = [], [], []
    j, x = np.meshgrid(np.arange(height + 1), np.arange(width), indexing="ij")
    i, y = np.meshgrid(np.arange(width + 1), np.arange(height), indexing="ij")
    slots = [
        (np.column_stack([(x.ravel() + 0.5) * CELL_M, j.ravel() * CELL_M]), np.array([1.0, 0.0])),
        (np.column_stack([i.ravel() * CELL_M, (y.ravel() + 0.5) * CELL_M]), np.array([0.0, 1.0])),
    ]
    for mid, along in slots:
        normal = np.array([-along[1], along[0]])
        base = mid[:, None, :] + ALONG_M[None, :, None] * along
        centre = base[:, :, None, :] + np.array(ACROSS_M)[None, None, :, None] * normal
        out_c.append(centre)
        out_a.append(base + SIDE_M * normal)
        out_b.append(base - SIDE_M * normal)
    return out_c, out_a, out_b


def _values(gray: Gray, pose: CameraPose, intrinsics: Intrinsics, xy: Array) -> Array:
    flat = xy.reshape(-1, 2)
    pts = np.column_stack([flat, np.full(len(flat), WALL_HEIGHT_M)])
    return _sample(gray, project(pose, intrinsics, pts)).reshape(xy.shape[:-1])


def _sees_robot(
    pose: CameraPose,
    intrinsics: Intrinsics,
    xy: Array,
    robot: Pose,
    half_m: tuple[float, float],
    height_m: float,
) -> npt.NDArray[np.bool_]:
    """Which wall-top-plane points (.., 2) look down onto a rectangle of the robot's top
    (``half_m``: half its length and width, centred on the body)."""
    flat = xy.reshape(-1, 2)
    pts = np.column_stack([flat, np.full(len(flat), WALL_HEIGHT_M)])
    on_top = ideal_to_plane(pose, intrinsics, project_ideal(pose, intrinsics, pts), height_m)
    c, s = math.cos(robot.theta_rad), math.sin(robot.theta_rad)
    dx, dy = on_top[:, 0] - robot.x_m, on_top[:, 1] - robot.y_m
    u, v = c * dx + s * dy, -s * dx + c * dy
    hidden = (np.abs(u) < half_m[0]) & (np.abs(v) < half_m[1])
    return np.asarray(hidden.reshape(xy.shape[:-1]))


def classify_slots(
    gray: Gray,
    pose: CameraPose,
    intrinsics: Intrinsics,
    width: int,
    height: int,
    robot: Pose | None,
    robot_height_m: float = ROBOT_HEIGHT_M,
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], Array, Array]:
    """h_walls, v_walls and each slot's score (above 1: a wall; NaN where the robot hides it).

    A slot's top is compared with the plane beside it on the side away from the camera:
    there the ray passes the partition and meets the floor, while on the near side it meets
    the partition's lit face (as bright as the top in a sunlit patch, where both saturate).
    Where the far side looks onto the robot's dark body, the near side is used.
    """
    centres, side_a, side_b = _slot_samples(width, height)
    camera_xy = pose.centre_m[:2]
    ratios = []
    for c, a, b in zip(centres, side_a, side_b, strict=True):
        top = _values(gray, pose, intrinsics, c).max(axis=2)
        value_a, value_b = _values(gray, pose, intrinsics, a), _values(gray, pose, intrinsics, b)
        mid = c[:, :, 1, :]
        normal = a - mid  # toward side a
        a_is_far = np.einsum("sak,sak->sa", mid - camera_xy, normal) > 0
        far = np.where(a_is_far, value_a, value_b)
        near = np.where(a_is_far, value_b, value_a)
        beside = far
        if robot is not None:
            body = (BODY_M[0] / 2 + 0.005, BODY_M[1] / 2 + 0.005)
            # A ray that meets the top, or the floor under the body, passes the body.
            on_a = _sees_robot(pose, intrinsics, a, robot, body, robot_height_m)
            on_a |= _sees_robot(pose, intrinsics, a, robot, body, 0.0)
            on_b = _sees_robot(pose, intrinsics, b, robot, body, robot_height_m)
            on_b |= _sees_robot(pose, intrinsics, b, robot, body, 0.0)
            far_on, near_on = np.where(a_is_far, on_a, on_b), np.where(a_is_far, on_b, on_a)
            beside = np.where(far_on, np.where(near_on, np.nan, near), far)
        # Against the threshold: a saturated top (a sunlit wall) has lost its contrast.
        ratio = (
            top / np.maximum(beside, 1.0) / np.where(top < SATURATED, SLOT_RATIO, SATURATED_RATIO)
        )
        # A spot of glare or the edge of a sunlit patch lights the far side less than the
        # middle: a top is also brighter than both sides, unless it is saturated or the far
        # side leaves no doubt (a sunlit patch's edge can light the near face more).
        both = top / np.maximum(np.maximum(value_a, value_b), 1.0)
        ratio[(both < SIDES_RATIO) & (top < SATURATED) & (ratio < CLEAR_RATIO)] = 0.0
        if robot is not None:
            card = (CARD_M / 2, CARD_M / 2)
            ratio[_sees_robot(pose, intrinsics, mid, robot, card, robot_height_m)] = np.nan
        seen = np.isfinite(ratio).any(axis=1)
        score = np.full(len(ratio), np.nan)
        score[seen] = np.nanmedian(ratio[seen], axis=1)
        ratios.append(score)
    h_ratio = ratios[0].reshape(height + 1, width)
    v_ratio = ratios[1].reshape(width + 1, height).T
    # A slot hidden whole by the card runs under the robot: no partition there.
    h_walls = np.nan_to_num(h_ratio, nan=0.0) > 1.0
    v_walls = np.nan_to_num(v_ratio, nan=0.0) > 1.0
    return h_walls, v_walls, h_ratio, v_ratio


def extract(
    gray: Gray,
    intrinsics: Intrinsics,
    name: str = "camera",
    robot_height_m: float = ROBOT_HEIGHT_M,
) -> Extraction:
    """The maze (validated: closed, or an error naming the cell) and the robot, if seen."""
    if gray.ndim != 2:
        raise ExtractionError(f"expected a grey-level frame, got an array of shape {gray.shape}")
    if (gray.shape[1], gray.shape[0]) != (intrinsics.width_px, intrinsics.height_px):
        intrinsics = intrinsics.scaled_to(gray.shape[1], gray.shape[0])
    mask = wall_mask(gray)
    corners = find_outline(mask, intrinsics)
    width, height = grid_size(mask, intrinsics, corners)
    pose = camera_pose(corners, width, height, intrinsics)
    area = (0.0, 0.0, width * CELL_M, height * CELL_M)
    fix = MarkerLocator(pose, intrinsics, robot_height_m, area).locate(gray)
    robot = None if fix is None else fix.pose
    h_walls, v_walls, h_ratio, v_ratio = classify_slots(
        gray, pose, intrinsics, width, height, robot, robot_height_m
    )
    maze = Maze(width, height, h_walls, v_walls, name=name)
    try:
        maze.validate()
    except BadInputError as err:
        raise ExtractionError(f"the walls seen do not close the maze: {err}") from None
    return Extraction(
        maze, pose, intrinsics, intrinsics.distort(corners), robot, (h_ratio, v_ratio)
    )
