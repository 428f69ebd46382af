"""Sensor rays against the maze: a small fan of rays models a reflective sensor's beam cone.

The maze's partitions and posts are axis-aligned boxes, so rays are traced against their
bounding boxes with the slab method, vectorised with numpy over every ray of a reading
and only the boxes near the robot; ``_kernels.c`` does the same trace one ray at a time in C for
the reflective sensors' readings. The boxes are read once from a space's static shapes
(those whose collision_type is a material; the robot's own shapes are never seen).
Called at sensor rates (20 Hz), never per physics step. Metres and radians, maze frame.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pymunk

from mazebot_lab.geometry import CELL_M
from mazebot_lab.sim import _kernels
from mazebot_lab.sim.world import MATERIALS, POST

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
NO_MATERIAL = 0  # in a material array: the ray met nothing within range
ORIGIN_SPREAD_M = 0.10  # one trace's rays start this close to its first ray's origin


@dataclass(frozen=True)
class RayHit:
    """What one ray (or the nearest of a fan) met.

    ``incidence_rad`` is the angle between the ray and the surface normal (0 = head-on);
    ``off_axis_rad`` is the ray's angle from the beam axis. Nothing within range:
    ``distance_m = inf`` and ``material = None``.
    """

    distance_m: float
    material: int | None
    incidence_rad: float = 0.0
    off_axis_rad: float = 0.0


@dataclass(frozen=True)
class Traced:
    """Rays traced in one go, arrays shaped like the rays: distance (inf: no hit), material
    (NO_MATERIAL: no hit) and the cosine of the incidence angle."""

    distance_m: FloatArray
    material: IntArray
    cos_incidence: FloatArray


@dataclass(frozen=True)
class PostFaces:
    """The posts' faces near a point, as pairs of parallel faces: first the pairs whose
    normal is along x (one per post), then those along y. ``n_*`` are the pair's bounds
    along its normal, ``t_*`` across it (m, maze frame)."""

    normal_x: npt.NDArray[np.bool_]
    n_lo: FloatArray
    n_hi: FloatArray
    t_lo: FloatArray
    t_hi: FloatArray


class _Nearby:
    """The boxes that touch a square block of grid cells."""

    def __init__(
        self,
        bounds: tuple[float, float, float, float],
        lo: FloatArray,
        hi: FloatArray,
        mat: IntArray,
    ) -> None:
        self.bounds = bounds  # the block: x0, y0, x1, y1 (m)
        self.lo_x, self.lo_y = lo[:, 0].copy(), lo[:, 1].copy()
        self.hi_x, self.hi_y = hi[:, 0].copy(), hi[:, 1].copy()
        self.material = mat
        self._post_faces: PostFaces | None = None

    @property
    def post_faces(self) -> PostFaces:
        """The block's post faces, built on first use."""
        if self._post_faces is None:
            post = self.material == POST
            lo_x, lo_y = self.lo_x[post], self.lo_y[post]
            hi_x, hi_y = self.hi_x[post], self.hi_y[post]
            n = len(lo_x)
            self._post_faces = PostFaces(
                normal_x=np.concatenate([np.ones(n, bool), np.zeros(n, bool)]),
                n_lo=np.concatenate([lo_x, lo_y]),
                n_hi=np.concatenate([hi_x, hi_y]),
                t_lo=np.concatenate([lo_y, lo_x]),
                t_hi=np.concatenate([hi_y, hi_x]),
            )
        return self._post_faces

    def slab(
        self, px: FloatArray, py: FloatArray, dx: FloatArray, dy: FloatArray
    ) -> tuple[FloatArray, IntArray, FloatArray]:
        """Distance to the first box each ray meets (inf: none), its material, cos incidence."""
        n = len(px)
        if len(self.material) == 0:
            return np.full(n, math.inf), np.zeros(n, np.int64), np.zeros(n)
        px2, py2 = px[:, None], py[:, None]
        inv_x, inv_y = (1.0 / dx)[:, None], (1.0 / dy)[:, None]
        tx1 = (self.lo_x - px2) * inv_x
        tx2 = (self.hi_x - px2) * inv_x
        ty1 = (self.lo_y - py2) * inv_y
        ty2 = (self.hi_y - py2) * inv_y
        tx_in = np.minimum(tx1, tx2)
        ty_in = np.minimum(ty1, ty2)
        # (in place: the exits are not needed once t_out is known)
        t_out = np.minimum(np.maximum(tx1, tx2, out=tx1), np.maximum(ty1, ty2, out=ty1), out=tx1)
        t = np.maximum(tx_in, ty_in)
        np.maximum(t, 0.0, out=t)
        np.putmask(t, t_out < t, math.inf)
        best = t.argmin(axis=1)
        flat = best + np.arange(0, n * len(self.material), len(self.material))
        # The face entered last (the larger entering t) is the one the ray met.
        x_face = tx_in.take(flat) >= ty_in.take(flat)
        cos_inc = np.where(x_face, np.abs(dx), np.abs(dy))
        return t.take(flat), self.material.take(best), cos_inc


class MazeBoxes:
    """The maze's static boxes, bucketed on the cell grid so a query sees only nearby ones."""

    def __init__(self, lo: FloatArray, hi: FloatArray, material: IntArray) -> None:
        self.lo = lo
        self.hi = hi
        self.material = material
        self._blocks: dict[tuple[int, int, int], _Nearby] = {}
        self._compiled: _kernels.Boxes | None = None

    @property
    def compiled(self) -> _kernels.Boxes:
        """The same boxes for the compiled trace (``_kernels.Boxes``), built on first use."""
        if self._compiled is None:
            self._compiled = _kernels.Boxes(
                np.ascontiguousarray(self.lo[:, 0]),
                np.ascontiguousarray(self.lo[:, 1]),
                np.ascontiguousarray(self.hi[:, 0]),
                np.ascontiguousarray(self.hi[:, 1]),
                np.ascontiguousarray(self.material, dtype=np.int64),
                CELL_M,
            )
        return self._compiled

    @classmethod
    def from_space(cls, space: pymunk.Space) -> MazeBoxes:
        shapes = [s for s in space.static_body.shapes if s.collision_type in MATERIALS]
        lo = np.array([(s.bb.left, s.bb.bottom) for s in shapes], dtype=float).reshape(-1, 2)
        hi = np.array([(s.bb.right, s.bb.top) for s in shapes], dtype=float).reshape(-1, 2)
        material = np.array([s.collision_type for s in shapes], dtype=np.int64)
        return cls(lo, hi, material)

    def _block(self, x_m: float, y_m: float, reach: int) -> _Nearby:
        """The boxes touching the cells within ``reach`` cells of the one holding (x, y)."""
        cx, cy = math.floor(x_m / CELL_M), math.floor(y_m / CELL_M)
        key = (cx, cy, reach)
        found = self._blocks.get(key)
        if found is None:
            x0, y0 = (cx - reach) * CELL_M, (cy - reach) * CELL_M
            x1, y1 = (cx + 1 + reach) * CELL_M, (cy + 1 + reach) * CELL_M
            inside = (
                (self.hi[:, 0] >= x0)
                & (self.lo[:, 0] <= x1)
                & (self.hi[:, 1] >= y0)
                & (self.lo[:, 1] <= y1)
            )
            found = _Nearby(
                (x0, y0, x1, y1), self.lo[inside], self.hi[inside], self.material[inside]
            )
            self._blocks[key] = found
        return found

    def post_faces_near(self, x_m: float, y_m: float) -> PostFaces:
        """The faces of the posts within a cell of (x, y)."""
        return self._block(x_m, y_m, 1).post_faces

    def trace(
        self, x_m: FloatArray, y_m: FloatArray, angle_rad: FloatArray, max_range_m: float
    ) -> Traced:
        """The first box each ray meets within ``max_range_m`` (rays: 1-d arrays).

        The rays should start within ORIGIN_SPREAD_M of the first (one robot's sensors). Rays are
        traced against the 3 x 3 cells around the first origin; a hit nearer than the
        block's edge is final (any other box lies beyond the edge), the rest are traced
        again against every box in range.
        """
        tiny = 1e-12
        dx = np.cos(angle_rad)
        dy = np.sin(angle_rad)
        dx = np.where(np.abs(dx) < tiny, tiny, dx)
        dy = np.where(np.abs(dy) < tiny, tiny, dy)
        block = self._block(float(x_m[0]), float(y_m[0]), 1)
        dist, material, cos_inc = block.slab(x_m, y_m, dx, dy)
        x0, y0, x1, y1 = block.bounds
        edge = np.minimum(np.minimum(x_m - x0, x1 - x_m), np.minimum(y_m - y0, y1 - y_m))
        again = (dist > edge) & (edge < max_range_m)
        if again.any():
            reach = math.ceil((max_range_m + ORIGIN_SPREAD_M) / CELL_M)
            wide = self._block(float(x_m[0]), float(y_m[0]), reach)
            d2, m2, c2 = wide.slab(x_m[again], y_m[again], dx[again], dy[again])
            dist[again], material[again], cos_inc[again] = d2, m2, c2
        met = dist <= max_range_m
        return Traced(
            np.where(met, dist, math.inf),
            np.where(met, material, NO_MATERIAL),
            np.where(met, cos_inc, 0.0),
        )


_BOXES: weakref.WeakKeyDictionary[pymunk.Space, MazeBoxes] = weakref.WeakKeyDictionary()


def boxes_of(space: pymunk.Space) -> MazeBoxes:
    """The maze boxes of ``space``, read from its static shapes on first use."""
    boxes = _BOXES.get(space)
    if boxes is None:
        boxes = MazeBoxes.from_space(space)
        _BOXES[space] = boxes
    return boxes


def fan(
    space: pymunk.Space,
    origin_xy: tuple[float, float],
    angle_rad: float,
    max_range_m: float,
    half_angle_rad: float,
    n_rays: int,
) -> tuple[RayHit, ...]:
    """One hit per ray of ``n_rays`` spread evenly over ``angle_rad +- half_angle_rad``."""
    if n_rays < 1:
        raise ValueError(f"n_rays={n_rays} must be at least 1")
    offsets = np.linspace(-half_angle_rad, half_angle_rad, n_rays) if n_rays > 1 else np.zeros(1)
    traced = boxes_of(space).trace(
        np.full(n_rays, origin_xy[0]),
        np.full(n_rays, origin_xy[1]),
        angle_rad + offsets,
        max_range_m,
    )
    return tuple(
        RayHit(
            float(traced.distance_m[i]),
            int(traced.material[i]) if traced.material[i] != NO_MATERIAL else None,
            math.acos(min(1.0, float(traced.cos_incidence[i]))),
            float(offsets[i]),
        )
        for i in range(n_rays)
    )


def cast(
    space: pymunk.Space,
    origin_xy: tuple[float, float],
    angle_rad: float,
    max_range_m: float,
    half_angle_rad: float,
    n_rays: int,
) -> RayHit:
    """The nearest hit over the beam's fan of rays."""
    return min(
        fan(space, origin_xy, angle_rad, max_range_m, half_angle_rad, n_rays),
        key=lambda h: h.distance_m,
    )
