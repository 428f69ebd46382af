"""Border crossings: the true ones from the pose, and how the detected borders match them.

A border is detected when the side sensors pass the posts (and the magnetometer sees the
landmark), so a true crossing is the moment the point between the side sensors, ``lead_m``
ahead of the body centre, passes from one cell into another.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.logs.topics import EVENTS, TRUTH_POSE

if TYPE_CHECKING:  # pandas is imported where it is used: a run never needs it
    import pandas as pd

FloatArray = npt.NDArray[np.float64]

BORDER_EVENT = "border_detected"
# At the exit speed (duty 90, about 11 cm/s) a landmark's y window of about 4 cm lasts
# about 0.4 s: a detection further than this from a crossing is not that crossing's.
DEFAULT_TOLERANCE_S = 0.4


CROSSING_COLUMNS = ("t_s", "x_m", "y_m", "from_x", "from_y", "to_x", "to_y")


def crossing_rows(
    t_s: FloatArray, x_m: FloatArray, y_m: FloatArray, theta_rad: FloatArray, lead_m: float
) -> list[tuple[float, float, float, int, int, int, int]]:
    """Every cell change of the point ``lead_m`` ahead of the body, from the pose samples,
    as rows of ``CROSSING_COLUMNS``: the time of the first sample in the new cell, the
    point midway between the two samples, the cell left and the cell entered. A step back
    over the same border right after crossing it (jitter on the line) cancels the crossing.
    """
    if len(t_s) < 2:
        return []
    x = x_m + lead_m * np.cos(theta_rad)
    y = y_m + lead_m * np.sin(theta_rad)
    cx = np.floor(x / CELL_M).astype(int)
    cy = np.floor(y / CELL_M).astype(int)
    rows: list[tuple[float, float, float, int, int, int, int]] = []
    for i in np.flatnonzero((np.diff(cx) != 0) | (np.diff(cy) != 0)).tolist():
        row = (
            float(t_s[i + 1]),
            float((x[i] + x[i + 1]) / 2),
            float((y[i] + y[i + 1]) / 2),
            int(cx[i]),
            int(cy[i]),
            int(cx[i + 1]),
            int(cy[i + 1]),
        )
        if rows and rows[-1][3:5] == row[5:7] and rows[-1][5:7] == row[3:5]:
            rows.pop()  # back where it came from: neither step was a crossing
        else:
            rows.append(row)
    return rows


def true_crossings(pose: pd.DataFrame, lead_m: float) -> pd.DataFrame:
    """``crossing_rows`` of a /truth/pose table (time as its index), as a table with the
    columns ``CROSSING_COLUMNS``."""
    import pandas as pd

    columns = list(CROSSING_COLUMNS)
    if len(pose) < 2:
        return pd.DataFrame(columns=columns)
    rows = crossing_rows(
        pose.index.to_numpy(dtype=float),
        pose["x_m"].to_numpy(),
        pose["y_m"].to_numpy(),
        pose["theta_rad"].to_numpy(),
        lead_m,
    )
    table = pd.DataFrame(rows, columns=columns)
    return table.astype({c: int for c in columns[3:]})


def detection_times_s(events: pd.DataFrame) -> list[float]:
    """The times (s) of the ``border_detected`` events of an /events table."""
    if events.empty or "type" not in events:
        return []
    return [float(t) for t in events.index[events["type"] == BORDER_EVENT]]


@dataclass(frozen=True)
class DetectionMatch:
    """Detections paired with true crossings, nearest first, each used once."""

    pairs: list[tuple[float, float]]  # (detection s, crossing s)
    false_s: list[float]  # detections with no crossing within the tolerance
    missed_s: list[float]  # crossings with no detection within the tolerance

    @property
    def lags_s(self) -> list[float]:
        """Detection time minus crossing time, per pair (s; negative = detected early)."""
        return [d - c for d, c in self.pairs]


def match_detections(
    detected_s: Sequence[float],
    crossings_s: Sequence[float],
    tolerance_s: float = DEFAULT_TOLERANCE_S,
) -> DetectionMatch:
    candidates = sorted(
        (abs(d - c), i, j)
        for i, d in enumerate(detected_s)
        for j, c in enumerate(crossings_s)
        if abs(d - c) <= tolerance_s
    )
    used_d: set[int] = set()
    used_c: set[int] = set()
    pairs: list[tuple[int, int]] = []
    for _, i, j in candidates:
        if i not in used_d and j not in used_c:
            used_d.add(i)
            used_c.add(j)
            pairs.append((i, j))
    pairs.sort()
    return DetectionMatch(
        pairs=[(float(detected_s[i]), float(crossings_s[j])) for i, j in pairs],
        false_s=[float(d) for i, d in enumerate(detected_s) if i not in used_d],
        missed_s=[float(c) for j, c in enumerate(crossings_s) if j not in used_c],
    )


def run_detections(
    topics: dict[str, pd.DataFrame], lead_m: float, tolerance_s: float = DEFAULT_TOLERANCE_S
) -> tuple[pd.DataFrame, DetectionMatch]:
    """A run's true crossings and its detections matched against them."""
    import pandas as pd

    crossings = true_crossings(topics.get(TRUTH_POSE, pd.DataFrame()), lead_m)
    events = topics.get(EVENTS, pd.DataFrame())
    match = match_detections(detection_times_s(events), list(crossings["t_s"]), tolerance_s)
    return crossings, match


def body_fraction_past_border(pose: Pose, length_m: float, width_m: float) -> float:
    """The share of the body's plan (a length x width rectangle about the pose) that has
    passed the cell border nearest to its centre, across the direction it faces.

    The border is the grid line nearest the centre along the axis the robot mostly faces;
    "past" is the side the robot faces. Sampled on a 40 x 40 grid of the rectangle (exact
    to 1/40 of a share for a robot square to the border, better than 0.5 % here).
    """
    along = (np.arange(40) + 0.5) / 40 * length_m - length_m / 2
    across = (np.arange(40) + 0.5) / 40 * width_m - width_m / 2
    u, w = np.meshgrid(along, across)
    cos_t, sin_t = math.cos(pose.theta_rad), math.sin(pose.theta_rad)
    if abs(cos_t) >= abs(sin_t):  # facing east or west: the border is a line x = const
        centre_m, facing, offsets = pose.x_m, math.copysign(1.0, cos_t), u * cos_t - w * sin_t
    else:
        centre_m, facing, offsets = pose.y_m, math.copysign(1.0, sin_t), u * sin_t + w * cos_t
    border_m = round(centre_m / CELL_M) * CELL_M
    return float(np.mean((centre_m + offsets - border_m) * facing > 0))
