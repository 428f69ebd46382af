"""The robot's path for Foxglove's trail: bounded in size, whole from the start.

Each trail message carries the whole path so far, so it must stay small however long the
run: points closer than the spacing to the last kept one are skipped, and when more than
``max_points`` are kept every other one is dropped and the spacing doubles. A lab run
(a few metres) keeps every centimetre; an hour's run (about 500 m) ends at about 0.5 m.
"""

from __future__ import annotations

import math

TRAIL_SPACING_M = 0.01  # finer than the 4 mm line is wide is invisible at a maze's scale
TRAIL_MAX_POINTS = 1000  # about 20 KiB a message in protobuf


class Trail:
    """Points (x_m, y_m) of a path, thinned as described above."""

    def __init__(self, spacing_m: float = TRAIL_SPACING_M, max_points: int = TRAIL_MAX_POINTS):
        if spacing_m <= 0 or max_points < 2:
            raise ValueError(
                f"trail spacing {spacing_m} m and max points {max_points} must be > 0, >= 2"
            )
        self.spacing_m = spacing_m
        self.max_points = max_points
        self._kept: list[tuple[float, float]] = []
        self._latest: tuple[float, float] | None = None

    def add(self, x_m: float, y_m: float) -> None:
        self._latest = (x_m, y_m)
        if self._kept:
            last_x, last_y = self._kept[-1]
            if math.hypot(x_m - last_x, y_m - last_y) < self.spacing_m:
                return
        self._kept.append((x_m, y_m))
        if len(self._kept) > self.max_points:
            self._kept = self._kept[::2]
            self.spacing_m *= 2

    @property
    def points_m(self) -> list[tuple[float, float]]:
        """The kept points from the start, ending where the robot is now."""
        if self._latest is None or (self._kept and self._kept[-1] == self._latest):
            return list(self._kept)
        return [*self._kept, self._latest]
