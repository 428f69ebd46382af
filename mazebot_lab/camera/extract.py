"""The maze and the robot from one overhead frame.

1. Outline: the wall tops are the brightest thin things in view; dividing the frame by
   its floor level (a grey opening wider than a wall, narrower than a cell, at six
   headings) leaves them at 2-3 times the floor; in a sunlit patch they are the saturated
   pixels. The outer contour of the largest bright region (and pieces of it a stretch of
   lost outer wall cut off), in ideal (distortion-free) pixels, gives four sides, each
   fitted as a line along the outer edge most of its stretches share. The grid found
   sets the opening's width (half a cell) and the walls are found again with it.
2. Grid size: on the wall-top plane every cell corner has a post, so the lattice lines
   of the right width and height are brighter than the lines midway between them.
3. Camera pose: the outline's corners are the outer faces of the corner partitions at the
   wall-top height (h = 0.100 m); with the lens known, solvePnP places the camera.
4. Slots: a partition's top is brighter than the wall-top plane 16 mm beyond it (the
   floor the ray meets past it), or than the floor on the near side where the far side
   looks onto the robot. Where the robot's marker card hides the plane the slot is judged
   from the rest of it, and a slot hidden whole runs under the robot, so it is open.
5. The walls make a Maze, which validation checks to be closed (naming a bad cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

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
SATURATED_RATIO = 1.12  # a saturated pixel against the floor level, for the wall-top mask
# A slot's saturated top against the plane beside it: clipped at 255 it has lost most of its
# contrast where the floor beside it is lit to 230-240 (a sunlit patch with glare).
SATURATED_SLOT_RATIO = 1.06
SIDES_RATIO = 1.1  # a partition's top against both sides (the near one its lit face)
SATURATED = 250  # grey level
FLOOR_TURNS = 6  # headings of the floor opening's square, over a right angle
WINDOW_CELLS = 0.5  # the floor opening's square against a cell
WINDOW_SLACK = 1.5  # a square up to this much larger than the cells call for is kept
MIN_WINDOW_PX = 3  # quarter-resolution px
SIDE_BAND = 0.05  # of a side's length: how far from the outline's corners' line its edge may be
SIDE_BINS = 24  # stretches of a side whose outermost points are fitted
SIDE_TOLERANCE = 0.003  # of a side's length: a point on the side's line
MIN_SIDE_STRETCHES = 6
MIN_ALONG_IN_VIEW = 3  # of a slot top's len(ALONG_M) samples, for it to be judged
MAPS_REUSE_PX = 0.3  # outline corners this close share their square maps
PIECE_REACH = 0.1  # of the outline's size: how far a piece of it may lie from the rest
MIN_PIECE_PX = 20  # contour points of a piece of wall top (less: noise)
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


@cache
def _floor_kernels(side: int) -> tuple[npt.NDArray[np.uint8], ...]:
    """Squares of ``side`` px turned through a right angle in FLOOR_TURNS steps."""
    n = math.ceil(side * math.sqrt(2)) | 1
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64) * side / 2
    out = []
    for k in range(FLOOR_TURNS):
        a = k * (math.pi / 2) / FLOOR_TURNS
        turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        quad = corners @ turn.T + (n - 1) / 2
        kernel = np.zeros((n, n), np.uint8)
        cv2.fillConvexPoly(kernel, np.round(quad * 16).astype(np.int32), 1, cv2.LINE_8, 4)
        out.append(kernel)
    return tuple(out)


def first_window_px(gray: Gray) -> int:
    """The floor opening's first square (quarter-resolution px): wide enough for the top and
    lit face of a wall seen from the side over the smallest maze filling the frame."""
    return max(5, round(min(int(gray.shape[0]), int(gray.shape[1])) / 40))


def floor_level(gray: Gray, window_px: int) -> Gray:
    """The floor's grey level under the thin bright walls: a grey opening (at a quarter of the
    resolution) by a square of ``window_px`` (quarter px), wider than a wall top with its lit
    face and narrower than a cell.

    The opening is the largest of those by the square at FLOOR_TURNS headings: a square
    fits into a corner of a sunlit patch only when it is turned as the patch is, and a
    corner left out would read as wall top (up to half the square deep).
    """
    h, w = gray.shape
    small = cv2.resize(gray, (w // 4, h // 4), interpolation=cv2.INTER_AREA)
    floor_small = small
    for k, kernel in enumerate(_floor_kernels(window_px)):
        opened = cv2.morphologyEx(small, cv2.MORPH_OPEN, kernel)
        floor_small = opened if k == 0 else cv2.max(floor_small, opened)
    return np.asarray(cv2.resize(floor_small, (w, h), interpolation=cv2.INTER_LINEAR), np.uint8)


def wall_mask(gray: Gray, window_px: int | None = None) -> npt.NDArray[np.uint8]:
    """255 where the frame is WALL_RATIO times brighter than the floor around it, or
    saturated and SATURATED_RATIO times brighter (a wall top in a sunlit patch, where the
    floor is lit 2-3 times as much and the top clips at 255)."""
    floor = floor_level(gray, first_window_px(gray) if window_px is None else window_px)
    level = cv2.multiply(floor, WALL_RATIO, dtype=cv2.CV_8U)
    mask = cv2.compare(gray, cv2.max(level, 12), cv2.CMP_GT)
    clipped_level = cv2.multiply(floor, SATURATED_RATIO, dtype=cv2.CV_8U)
    clipped = cv2.compare(gray, cv2.max(clipped_level, SATURATED - 1), cv2.CMP_GT)
    return np.asarray(cv2.bitwise_or(mask, clipped), dtype=np.uint8)


def outline_and_grid(gray: Gray, intrinsics: Intrinsics) -> tuple[Array, tuple[int, int]]:
    """The outline's corners (ideal px) and the grid size, with the floor's window fitted to
    the cells found.

    The first window suits the largest cells; over smaller cells a sunlit patch narrower
    than it (or a corner of one) would read as wall top, so the walls are found again with
    the window the cells found call for (WINDOW_CELLS of a cell). While no window has found
    a maze, half of the last is tried.
    """
    window = first_window_px(gray)
    tried: set[int] = set()
    found: tuple[Array, tuple[int, int]] | None = None
    error: ExtractionError | None = None
    made: tuple[Array, Maps] | None = None  # the last corners' square maps
    while window not in tried and window >= MIN_WINDOW_PX:
        tried.add(window)
        mask = wall_mask(gray, window)
        try:
            corners = find_outline(mask, intrinsics)
            if made is None or np.abs(made[0] - corners).max() > MAPS_REUSE_PX:
                made = (corners, square_maps(intrinsics, corners))
            size = grid_size(mask, intrinsics, corners, made[1])
        except ExtractionError as err:
            if found is not None:  # the cells' window finds less than the first one did
                break
            error = error or err
            window //= 2
            continue
        found = (corners, size)
        sides = np.linalg.norm(corners - np.roll(corners, -1, axis=0), axis=1)
        cell_px = min((sides[0] + sides[2]) / 2 / size[0], (sides[1] + sides[3]) / 2 / size[1])
        fit = max(MIN_WINDOW_PX, round(WINDOW_CELLS * cell_px / 4))
        if fit >= window / WINDOW_SLACK:
            break
        window = fit
    if found is None:
        assert error is not None
        raise error
    return found


def _fit_side(points: Array, a: Array, b: Array, centre: Array) -> tuple[Array, Array]:
    """A line (point, direction) along the outer edge of the contour points near the side a-b.

    Where an outer wall's top is lost (a sunlit patch beside it, glare) the contour runs
    inside it, and a sunlit patch beyond it can add bright floor outside: the outermost
    contour point of each of SIDE_BINS stretches of the side is taken, the line through
    most of them is found by trying every pair, and the contour points on it are fitted.
    """
    length = float(np.linalg.norm(b - a))
    d = (b - a) / length
    normal = np.array([-d[1], d[0]])
    if normal @ ((a + b) / 2 - centre) < 0:
        normal = -normal  # outward
    rel = points - a
    t = rel @ d / length
    off = rel @ normal
    near = (t > 0.04) & (t < 0.96) & (np.abs(off) < max(6.0, SIDE_BAND * length))
    if np.count_nonzero(near) < 10:
        raise ExtractionError("no maze found: a side of the outline has too few wall pixels")
    pts, t_near, off_near = points[near], t[near], off[near]
    stretch = np.minimum(((t_near - 0.04) / 0.92 * SIDE_BINS).astype(int), SIDE_BINS - 1)
    order = np.lexsort((-off_near, stretch))  # by stretch, outermost first
    first = order[np.r_[True, np.diff(stretch[order]) != 0]]
    outer = pts[first]
    tol = max(1.5, SIDE_TOLERANCE * length)
    if len(outer) >= 2:
        i, j = np.triu_indices(len(outer), 1)
        u = outer[j] - outer[i]
        u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-9)
        # Distance of every outermost point from every pair's line.
        rel_o = outer[None, :, :] - outer[i][:, None, :]
        dist = np.abs(rel_o[..., 0] * u[:, None, 1] - rel_o[..., 1] * u[:, None, 0])
        support = (dist < tol).sum(axis=1)
        k = int(np.argmax(support))
        base, along = outer[i[k]], u[k]
        rel_p = pts - base
        on_line = np.abs(rel_p[:, 0] * along[1] - rel_p[:, 1] * along[0]) < tol
        if support[k] >= MIN_SIDE_STRETCHES and np.count_nonzero(on_line) >= 10:
            pts = pts[on_line]
    vx, vy, x0, y0 = cv2.fitLine(pts.astype(np.float32), cv2.DIST_HUBER, 0, 0.01, 0.01).ravel()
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
    # By the area inside its hull: an outer wall lost for a stretch (in a sunlit patch)
    # leaves the contour open there, its own area a thin strip's.
    hulls = [cv2.convexHull(c) for c in contours]
    pick = max(range(len(contours)), key=lambda k: cv2.contourArea(hulls[k]))
    contour, area = contours[pick], cv2.contourArea(hulls[pick])
    if area < 0.02 * mask.size:
        raise ExtractionError(
            f"no maze found: the largest bright outline covers {100 * area / mask.size:.1f} % "
            "of the frame (a maze fills at least 2 %)"
        )
    # Where the outer wall is lost for a stretch, a corner of the maze can come apart from
    # the rest: pieces of wall top beside the largest one's hull are part of the outline.
    reach = PIECE_REACH * math.sqrt(area)
    main_hull = hulls[pick].astype(np.float32)
    pieces = [contour]
    for k, other in enumerate(contours):
        if k == pick or len(other) < MIN_PIECE_PX:
            continue
        probe = other.reshape(-1, 2)[:: max(1, len(other) // 8)].astype(np.float32)
        gap = max(cv2.pointPolygonTest(main_hull, (float(x), float(y)), True) for x, y in probe)
        if gap > -reach:
            pieces.append(other)
    joined = np.concatenate([p.reshape(-1, 2) for p in pieces])
    points = intrinsics.undistort(joined.astype(np.float64))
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
    centre = quad.mean(axis=0)
    sides = [_fit_side(points, quad[k], quad[(k + 1) % 4], centre) for k in range(4)]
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


Maps = tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]


def square_maps(intrinsics: Intrinsics, corners: Array) -> Maps:
    """Maps that show the frame square-on: the outline's unit square at RECTIFIED_PX (rows
    north first)."""
    h = _homography(corners)

    def to_px(cr: Array) -> Array:
        uv = np.column_stack([cr[:, 0] / RECTIFIED_PX, 1 - cr[:, 1] / RECTIFIED_PX])
        return intrinsics.distort(_apply(h, uv))

    return smooth_maps(to_px, (RECTIFIED_PX, RECTIFIED_PX))


def grid_size(
    mask: Gray, intrinsics: Intrinsics, corners: Array, maps: Maps | None = None
) -> tuple[int, int]:
    """The maze's width and height in cells: the wall-top mask, the outline's corners (and
    their ``square_maps``, when already made)."""
    h = _homography(corners)
    side_px = (
        float(
            min(np.linalg.norm(corners[1] - corners[0]), np.linalg.norm(corners[2] - corners[3]))
        ),
        float(
            min(np.linalg.norm(corners[3] - corners[0]), np.linalg.norm(corners[2] - corners[1]))
        ),
    )

    if maps is None:
        maps = square_maps(intrinsics, corners)
    square = cv2.remap(mask, maps[0], maps[1], cv2.INTER_LINEAR)
    inner = slice(RECTIFIED_PX // 50, RECTIFIED_PX - RECTIFIED_PX // 50)
    profiles: tuple[Array, Array] = (
        np.asarray(
            cv2.reduce(square[inner], 0, cv2.REDUCE_AVG, dtype=cv2.CV_64F), np.float64
        ).ravel(),
        np.asarray(
            cv2.reduce(square[:, inner], 1, cv2.REDUCE_AVG, dtype=cv2.CV_64F), np.float64
        ).ravel()[::-1],
    )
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


def _values(
    gray: Gray, pose: CameraPose, intrinsics: Intrinsics, xy: Array, z_m: float = WALL_HEIGHT_M
) -> Array:
    flat = xy.reshape(-1, 2)
    pts = np.column_stack([flat, np.full(len(flat), z_m)])
    return _sample(gray, project(pose, intrinsics, pts)).reshape(xy.shape[:-1])


def _sees_robot(
    pose: CameraPose,
    intrinsics: Intrinsics,
    xy: Array,
    robot: Pose,
    half_m: tuple[float, float],
    height_m: float,
    z_m: float = WALL_HEIGHT_M,
) -> npt.NDArray[np.bool_]:
    """Which points (.., 2) of the plane at ``z_m`` (the wall tops') are seen through a
    rectangle of the robot's top (``half_m``: half its length and width, centred on the body)."""
    flat = xy.reshape(-1, 2)
    pts = np.column_stack([flat, np.full(len(flat), z_m)])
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
    Where the far side looks onto the robot's dark body, the floor on the near side is used
    (SIDE_M from the centre line on the floor itself, clear of the lit face).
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
        beside = far
        if robot is not None:
            body = (BODY_M[0] / 2 + 0.005, BODY_M[1] / 2 + 0.005)
            # A ray that meets the top, or the floor under the body, passes the body.
            on_a = _sees_robot(pose, intrinsics, a, robot, body, robot_height_m)
            on_a |= _sees_robot(pose, intrinsics, a, robot, body, 0.0)
            on_b = _sees_robot(pose, intrinsics, b, robot, body, robot_height_m)
            on_b |= _sees_robot(pose, intrinsics, b, robot, body, 0.0)
            far_on = np.where(a_is_far, on_a, on_b)
            # The floor beside the near face: the camera sees it past this partition.
            near_xy = np.where(a_is_far[..., None], b, a)
            near_floor = _values(gray, pose, intrinsics, near_xy, 0.0)
            floor_on = _sees_robot(pose, intrinsics, near_xy, robot, body, robot_height_m, 0.0)
            floor_on |= _sees_robot(pose, intrinsics, near_xy, robot, body, 0.0, 0.0)
            beside = np.where(far_on, np.where(floor_on, np.nan, near_floor), far)
        # Against the threshold: a saturated top (a sunlit wall) has lost its contrast.
        ratio = (
            top
            / np.maximum(beside, 1.0)
            / np.where(top < SATURATED, SLOT_RATIO, SATURATED_SLOT_RATIO)
        )
        # A spot of glare or the edge of a sunlit patch lights the far side less than the
        # middle: a top is also brighter than both sides, unless it is saturated or the far
        # side leaves no doubt (a sunlit patch's edge can light the near face more).
        both = top / np.maximum(np.maximum(value_a, value_b), 1.0)
        ratio[(both < SIDES_RATIO) & (top < SATURATED) & (ratio < CLEAR_RATIO)] = 0.0
        if robot is not None:
            card = (CARD_M / 2, CARD_M / 2)
            ratio[_sees_robot(pose, intrinsics, mid, robot, card, robot_height_m)] = np.nan
        # A sample off the frame's edge says nothing (the rest of the slot judges it; too
        # few left is an error before this, see slot_out_of_view).
        ratio[~_tops_in_view(pose, intrinsics, c)] = np.nan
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


def _tops_in_view(pose: CameraPose, intrinsics: Intrinsics, centre: Array) -> npt.NDArray[np.bool_]:
    """Which along-samples (S, A) of slots' tops ``centre`` (S, A, 3, 2) the frame holds."""
    flat = centre.reshape(-1, 2)
    px = project(pose, intrinsics, np.column_stack([flat, np.full(len(flat), WALL_HEIGHT_M)]))
    w, h = intrinsics.width_px, intrinsics.height_px
    ok = (px[:, 0] >= 0) & (px[:, 0] <= w - 1) & (px[:, 1] >= 0) & (px[:, 1] <= h - 1)
    return np.asarray(ok.reshape(centre.shape[:-1]).all(axis=2))


def slot_out_of_view(
    pose: CameraPose, intrinsics: Intrinsics, width: int, height: int
) -> str | None:
    """The first slot (as "south side of cell (x, y)") with fewer than MIN_ALONG_IN_VIEW of
    its top's samples inside the frame; None when every slot can be judged."""
    centres, _, _ = _slot_samples(width, height)
    for horizontal, centre in zip((True, False), centres, strict=True):
        enough = _tops_in_view(pose, intrinsics, centre).sum(axis=1) >= MIN_ALONG_IN_VIEW
        if enough.all():
            continue
        k = int(np.argmin(enough))
        if horizontal:  # slot k = j * width + x: the south side of row j, or the maze's north
            j, x = divmod(k, width)
            if j < height:
                return f"south side of cell ({x}, {j})"
            return f"north side of cell ({x}, {j - 1})"
        i, y = divmod(k, height)  # slot k = i * height + y
        return f"west side of cell ({i}, {y})" if i < width else f"east side of cell ({i - 1}, {y})"
    return None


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
    corners, (width, height) = outline_and_grid(gray, intrinsics)
    pose = camera_pose(corners, width, height, intrinsics)
    area = (0.0, 0.0, width * CELL_M, height * CELL_M)
    outside = slot_out_of_view(pose, intrinsics, width, height)
    if outside is not None:
        raise ExtractionError(
            f"the maze is not all in view: the {outside} is outside the frame "
            f"({width}x{height} cells found)"
        )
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
