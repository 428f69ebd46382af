"""Table 3 rebuilt from logs: side-sensor readings by the partitions beside the robot and its
place across the corridor, beside the paper's intervals.

A reading counts when the robot drives straight along a corridor (exit or entrance, heading
within ``max_heading_error_rad`` of the corridor) and both side sensors face the middle part
of a cell side, ``post_margin_m`` or more from its posts (posts glint; Table 3 is about
partitions).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from mazebot_lab.config.ranges import check_table3
from mazebot_lab.config.schema import Table3Config, Table3Position, Table3Row
from mazebot_lab.errors import BadInputError, ConfigError
from mazebot_lab.geometry import CELL_M, Heading
from mazebot_lab.logs.topics import CONTROL_STATE, REFLECTANCE, TRUTH_POSE
from mazebot_lab.report.run_data import RunData

# (pL, pR) -> position -> (tdL interval, tdR interval), us: Table 3 as the analyses read it.
Intervals = dict[tuple[int, int], dict[str, tuple[tuple[int, int], tuple[int, int]]]]
POSITIONS = tuple(str(p) for p in Table3Position)  # RL, RC, RR
LINEAR_OPERATIONS = ("exit_cell", "enter_cell")
HEADINGS = (Heading.E, Heading.N, Heading.W, Heading.S)  # by quarter turns from east


def table3_intervals(table: Table3Config) -> Intervals:
    """The config's Table 3 rows as (pL, pR) -> position -> (tdL, tdR) intervals."""
    out: Intervals = {}
    for row in table.rows:
        pair = (int(row.partitions[0]), int(row.partitions[1]))
        left = (int(row.td_left_us[0]), int(row.td_left_us[1]))
        right = (int(row.td_right_us[0]), int(row.td_right_us[1]))
        out.setdefault(pair, {})[str(row.position)] = (left, right)
    return out


def logged_table3(run: RunData) -> Table3Config:
    """Table 3 as the run's logged config gives it (``sensors.table3``)."""
    try:
        data: Any = run.config["sensors"]["table3"]
        table = Table3Config(
            close_gap_m=float(data["close_gap_m"]),
            rows=[
                Table3Row(
                    partitions=[int(v) for v in row["partitions"]],
                    position=Table3Position(row["position"]),
                    td_left_us=[int(v) for v in row["td_left_us"]],
                    td_right_us=[int(v) for v in row["td_right_us"]],
                )
                for row in data["rows"]
            ],
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise BadInputError(
            f"run '{run.run_dir}': its logged config has no usable sensors.table3 ({exc!r})"
        ) from None
    try:
        check_table3(table)
    except ConfigError as exc:
        raise BadInputError(f"run '{run.run_dir}': logged {exc}") from None
    return table


def logged_corridor_m(run: RunData) -> float:
    """The corridor between partition faces in the run's maze (its logged thickness)."""
    try:
        return CELL_M - float(run.config["maze"]["partition_thickness_m"])
    except (KeyError, TypeError, ValueError):
        raise BadInputError(
            f"run '{run.run_dir}': its logged config has no maze.partition_thickness_m"
        ) from None


def side_samples(
    run: RunData,
    max_heading_error_rad: float = 0.1,
    post_margin_m: float = 0.035,
) -> pd.DataFrame:
    """One row per usable side-sensor reading: ``tdL_us``, ``tdR_us``, ``pL``, ``pR``,
    ``position`` (RL/RC/RR), ``gap_left_m``, ``gap_right_m``, ``cell_x``, ``cell_y``."""
    columns = ["tdL_us", "tdR_us", "pL", "pR", "position", "gap_left_m", "gap_right_m"]
    refl = run.topic(REFLECTANCE)
    pose = run.topic(TRUTH_POSE)
    state = run.topic(CONTROL_STATE)
    if refl.empty or pose.empty or state.empty:
        return pd.DataFrame(columns=[*columns, "cell_x", "cell_y"])
    frame = pd.merge_asof(
        refl[["side_left_us", "side_right_us"]].reset_index(),
        pose[["x_m", "y_m", "theta_rad"]].reset_index(),
        on="t_s",
        direction="nearest",
        tolerance=0.03,
    )
    frame = pd.merge_asof(frame, state[["operation"]].reset_index(), on="t_s", direction="backward")
    frame = frame.dropna(subset=["x_m", "operation"])
    frame = frame[frame["operation"].isin(LINEAR_OPERATIONS)]
    theta = frame["theta_rad"].to_numpy(dtype=float)
    quarter = np.round(theta / (np.pi / 2)).astype(int) % 4
    heading_rad = quarter * (np.pi / 2)
    error = np.angle(np.exp(1j * (theta - heading_rad)))
    fx, fy = np.round(np.cos(heading_rad)), np.round(np.sin(heading_rad))  # along the corridor
    lx, ly = -fy, fx  # to the left
    ahead_m = run.sensor_x_m("side_")
    sx = frame["x_m"].to_numpy() + ahead_m * fx
    sy = frame["y_m"].to_numpy() + ahead_m * fy
    cell_x, cell_y = np.floor(sx / CELL_M).astype(int), np.floor(sy / CELL_M).astype(int)
    along_m = (sx - (cell_x + 0.5) * CELL_M) * fx + (sy - (cell_y + 0.5) * CELL_M) * fy
    offset_m = (frame["x_m"].to_numpy() - (cell_x + 0.5) * CELL_M) * lx + (
        frame["y_m"].to_numpy() - (cell_y + 0.5) * CELL_M
    ) * ly
    inside = (cell_x >= 0) & (cell_x < run.maze.width) & (cell_y >= 0) & (cell_y < run.maze.height)
    keep = (np.abs(error) <= max_heading_error_rad) & (
        np.abs(along_m) <= CELL_M / 2 - post_margin_m
    )
    keep &= inside
    half_body = float(run.config["robot"]["body_width_m"]) / 2
    corridor_m = logged_corridor_m(run)
    close_gap_m = logged_table3(run).close_gap_m
    out = pd.DataFrame(
        {
            "tdL_us": frame["side_left_us"].to_numpy(),
            "tdR_us": frame["side_right_us"].to_numpy(),
            "gap_left_m": corridor_m / 2 - half_body - offset_m,
            "gap_right_m": corridor_m / 2 - half_body + offset_m,
            "cell_x": cell_x,
            "cell_y": cell_y,
            "quarter": quarter,
        },
        index=pd.Index(frame["t_s"].to_numpy(), name="t_s"),
    )[keep]
    walls = [
        (
            int(run.maze.wall((cx, cy), HEADINGS[q].turned(-1))),
            int(run.maze.wall((cx, cy), HEADINGS[q].turned(1))),
        )
        for cx, cy, q in zip(out["cell_x"], out["cell_y"], out["quarter"], strict=True)
    ]
    out["pL"] = [w[0] for w in walls]
    out["pR"] = [w[1] for w in walls]
    out["position"] = np.where(
        out["gap_left_m"] < close_gap_m,
        "RL",
        np.where(out["gap_right_m"] < close_gap_m, "RR", "RC"),
    )
    return out[[*columns, "cell_x", "cell_y"]]


def rebuild_table3(samples: pd.DataFrame, table: Table3Config) -> pd.DataFrame:
    """Per Table 3 cell: readings, the observed 5-95 % range and median of tdL and tdR (us),
    the paper's intervals (``table``, the config's) and the share of readings inside them."""
    rows = []
    for (p_left, p_right), by_position in table3_intervals(table).items():
        for position in POSITIONS:
            (l_lo, l_hi), (r_lo, r_hi) = by_position[position]
            cell = samples[
                (samples["pL"] == p_left)
                & (samples["pR"] == p_right)
                & (samples["position"] == position)
            ]
            row: dict[str, object] = {"pL pR": f"{p_left} {p_right}", "position": position}
            row["n"] = len(cell)
            for side, lo, hi in (("tdL", l_lo, l_hi), ("tdR", r_lo, r_hi)):
                td = cell[f"{side}_us"].to_numpy(dtype=float)
                row[f"{side} paper"] = f"{lo}-{hi}"
                if len(td):
                    p5, p50, p95 = np.percentile(td, [5, 50, 95])
                    row[f"{side} observed"] = f"{p5:.0f}-{p95:.0f}"
                    row[f"{side} median"] = float(p50)
                    row[f"{side} inside"] = float(np.mean((td >= lo) & (td <= hi)))
                else:
                    row[f"{side} observed"] = "-"
                    row[f"{side} median"] = np.nan
                    row[f"{side} inside"] = np.nan
            rows.append(row)
    return pd.DataFrame(rows)
