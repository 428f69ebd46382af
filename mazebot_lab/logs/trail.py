"""The robot's path for Foxglove's trail: bounded in size, whole from the start.

Each trail message carries the whole path so far, so it must stay small however long the
run: points closer than the spacing to the last kept one are skipped, and when more than
``max_points`` are kept every other one is dropped and the spacing doubles. A lab run
(a few metres) keeps every centimetre; an hour's run (about 500 m) ends at about 0.5 m.
The points are kept as (x_m, y_m) pairs; the recorder encodes a trail message from them
in C (``_kernels.line_strip_scene``, foxglove-sdk's bytes for ``scene.trail_scene``).
"""

from __future__ import annotations

import math

from foxglove.messages import Point3

TRAIL_SPACING_M = 0.01  # finer than the 4 mm line is wide is invisible at a maze's scale
TRAIL_MAX_POINTS = 1000  # about 20 KiB a message in protobuf
TRAIL_Z_M = 0.001  # just above the floor: the height of the line's pose, its points at 0


class Trail:
    """Points of a path in the maze frame (m), thinned as described above."""

    def __init__(self, spacing_m: float = TRAIL_SPACING_M, max_points: int = TRAIL_MAX_POINTS):
        if spacing_m <= 0 or max_points < 2:
            raise ValueError(
                f"trail spacing {spacing_m} m and max points {max_points} must be > 0, >= 2"
            )
        self.spacing_m = spacing_m
        self.max_points = max_points
        self._kept_m: list[tuple[float, float]] = []  # (x_m, y_m)
        self._latest: tuple[float, float] | None = None  # where the robot is, if not kept

    def add(self, x_m: float, y_m: float) -> None:
        if self._kept_m:
            last_x, last_y = self._kept_m[-1]
            if math.hypot(x_m - last_x, y_m - last_y) < self.spacing_m:
                self._latest = (x_m, y_m)
                return
        self._kept_m.append((x_m, y_m))
        self._latest = None
        if len(self._kept_m) > self.max_points:
            self._kept_m = self._kept_m[::2]
            self.spacing_m *= 2

    @property
    def points(self) -> list[Point3]:
        """The kept points from the start, ending where the robot is now, as Foxglove's
        points in the trail line's frame (z 0: ``scene.trail_scene(points, t, TRAIL_Z_M)``
        lifts the line), the reference the recorder's compiled trail is tested against."""
        return [Point3(x=x_m, y=y_m, z=0.0) for x_m, y_m in self.points_m]

    @property
    def points_m(self) -> list[tuple[float, float]]:
        """The same points as (x_m, y_m)."""
        return self._kept_m if self._latest is None else [*self._kept_m, self._latest]
