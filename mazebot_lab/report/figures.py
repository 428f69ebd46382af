"""The report's figures, each a function of analysed data returning a matplotlib Figure."""

from __future__ import annotations

from collections.abc import Sequence
from io import BytesIO

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mazebot_lab.logs.topics import CONTROL_STATE, MAGNETOMETER, REFLECTANCE, TRUTH_POSE
from mazebot_lab.maze.draw import draw_maze, draw_path
from mazebot_lab.report.crossings import DetectionMatch, detection_times_s
from mazebot_lab.report.run_data import RunData

BIN_COLOURS = ("#d62728", "#2ca02c", "#1f77b4", "#bbbbbb")  # Table 4 bins, near to far
OPERATION_COLOURS = {
    "change_orientation": "tab:orange",
    "exit_cell": "tab:blue",
    "enter_cell": "tab:green",
    "idle": "#cccccc",
    "stopped": "tab:red",
}


def trajectory_figure(run: RunData, crossings: pd.DataFrame) -> Figure:
    """The maze, the planned path, the true trajectory, and where the side sensors were
    when a border was detected and when they truly crossed one."""
    size = max(4.0, min(9.0, 0.6 * max(run.maze.width, run.maze.height)))
    fig = Figure(figsize=(size + 2.5, size))
    ax = fig.add_subplot()
    draw_maze(ax, run.maze)
    cells = [(int(c[0]), int(c[1])) for c in run.summary.get("planned_cells") or []]
    draw_path(ax, cells, color="tab:green", linestyle="--", label="planned path")
    pose = run.topic(TRUTH_POSE)
    if not pose.empty:
        ax.plot(pose["x_m"], pose["y_m"], color="tab:red", lw=1.2, label="true trajectory")
        detected = pose.reindex(detection_times_s(run.topic("/events")), method="nearest")
        lead_m = run.sensor_x_m()
        ax.scatter(
            detected["x_m"] + lead_m * np.cos(detected["theta_rad"]),
            detected["y_m"] + lead_m * np.sin(detected["theta_rad"]),
            marker="o",
            s=30,
            facecolor="none",
            edgecolor="black",
            zorder=5,
            label="border detected",
        )
    if not crossings.empty:
        ax.scatter(
            crossings["x_m"],
            crossings["y_m"],
            marker="x",
            s=30,
            color="tab:purple",
            zorder=6,
            label="true crossing",
        )
    ax.set_title(f"{run.maze.name}: {run.summary.get('outcome')}")
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    return fig


def _shade_bins(ax: Axes, bins_us: Sequence[Sequence[int]], top_us: float) -> None:
    for (lo, hi), colour in zip(bins_us, BIN_COLOURS, strict=False):
        ax.axhspan(lo, min(hi, top_us), color=colour, alpha=0.12, lw=0)
        if lo < top_us:
            ax.text(
                1.001,
                (lo + min(hi, top_us)) / 2,
                f"{lo}-{hi}",
                fontsize=7,
                va="center",
                transform=ax.get_yaxis_transform(),
            )


def sensor_traces_figure(run: RunData, top_us: float = 300.0) -> Figure:
    """Side sensors over Table 4's bins (read from the logged controller config), the front
    sensors against the stop threshold, and the magnetometer's y and z against the border
    threshold; detected borders as vertical lines."""
    controller = run.config["controller"]
    refl = run.topic(REFLECTANCE)
    mag = run.topic(MAGNETOMETER)
    fig = Figure(figsize=(10, 8))
    axes = fig.subplots(4, 1, sharex=True)
    sides = (
        ("side_left_us", "tdL (us)", controller["linear"]["td_left_bins_us"]),
        ("side_right_us", "tdR (us)", controller["linear"]["td_right_bins_us"]),
    )
    for ax, (column, label, bins) in zip(axes[:2], sides, strict=True):
        _shade_bins(ax, bins, top_us)
        if column in refl:
            ax.plot(refl.index, refl[column].clip(upper=top_us), lw=0.8, color="black")
        ax.set_ylim(0, top_us)
        ax.set_ylabel(label)
    axes[0].set_title("side sensors over Table 4's bins (readings above the plot shown at its top)")
    for column in ("front_left_us", "front_right_us"):
        if column in refl:
            axes[2].plot(refl.index, refl[column].clip(upper=top_us), lw=0.8, label=column)
    axes[2].axhline(
        controller["front_stop_us"], color="tab:red", ls="--", lw=0.8, label="front stop"
    )
    axes[2].set_ylim(0, top_us)
    axes[2].set_ylabel("front (us)")
    axes[2].legend(fontsize=7, loc="upper right")
    for column in ("y_uT", "z_uT"):
        if column in mag:
            axes[3].plot(mag.index, mag[column], lw=0.8, label=column)
    axes[3].axhline(
        controller["border"]["y_threshold_uT"],
        color="tab:red",
        ls="--",
        lw=0.8,
        label="y threshold",
    )
    axes[3].set_ylabel("flux (uT)")
    axes[3].legend(fontsize=7, loc="upper right")
    for t in detection_times_s(run.topic("/events")):
        for ax in axes:
            ax.axvline(t, color="tab:purple", lw=0.5, alpha=0.6)
    axes[3].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def operation_segments(state: pd.DataFrame) -> pd.DataFrame:
    """The supervising level's operations as spans: ``operation``, ``start_s``, ``end_s``."""
    if state.empty:
        return pd.DataFrame(columns=["operation", "start_s", "end_s"])
    ops = state["operation"]
    starts = ops.ne(ops.shift())
    times = state.index.to_numpy(dtype=float)
    step = float(pd.Series(times).diff().median()) if len(times) > 1 else 0.05
    start_idx = list(starts.to_numpy().nonzero()[0])
    ends = [*(times[i] for i in start_idx[1:]), times[-1] + step]
    return pd.DataFrame(
        {"operation": ops.iloc[start_idx].to_numpy(), "start_s": times[start_idx], "end_s": ends}
    )


def operations_figure(run: RunData, match: DetectionMatch) -> Figure:
    """The operations on a timeline, above detected borders against true crossings."""
    segments = operation_segments(run.topic(CONTROL_STATE))
    fig = Figure(figsize=(10, 2.8))
    ax_ops, ax_b = fig.subplots(2, 1, sharex=True, height_ratios=[1, 1])
    for operation, group in segments.groupby("operation"):
        ax_ops.broken_barh(
            list(zip(group["start_s"], group["end_s"] - group["start_s"], strict=True)),
            (0, 1),
            color=OPERATION_COLOURS.get(str(operation), "tab:gray"),
            label=str(operation),
        )
    ax_ops.set_yticks([])
    ax_ops.set_ylabel("operation")
    ax_ops.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, 1.6))
    crossings = [c for _, c in match.pairs] + match.missed_s
    detections = [d for d, _ in match.pairs] + match.false_s
    ax_b.eventplot([crossings, detections], lineoffsets=[1, 0], colors=["tab:purple", "black"])
    ax_b.scatter(
        match.false_s,
        [0] * len(match.false_s),
        marker="v",
        color="tab:red",
        zorder=3,
        label="false",
    )
    ax_b.scatter(
        match.missed_s,
        [1] * len(match.missed_s),
        marker="v",
        color="tab:orange",
        zorder=3,
        label="missed",
    )
    ax_b.set_yticks([0, 1], ["detected", "true crossing"])
    ax_b.set_ylabel("borders")
    ax_b.set_xlabel("sim time t (s)")
    if match.false_s or match.missed_s:
        ax_b.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def rate_figure(
    rates: pd.DataFrame, x: str, hue: str | None = None, what: str = "success rate"
) -> Figure:
    """Rates (``rate``, ``ci_low``, ``ci_high`` columns) as points with interval bars."""
    fig = Figure(figsize=(6.5, 3.6))
    ax = fig.add_subplot()
    groups = [(None, rates)] if hue is None else list(rates.groupby(hue, sort=True))
    categories = list(dict.fromkeys(rates[x].astype(str)))
    width = 0.6 / max(1, len(groups))
    for k, (name, group) in enumerate(groups):
        pos = [categories.index(str(v)) + (k - (len(groups) - 1) / 2) * width for v in group[x]]
        ax.errorbar(
            pos,
            group["rate"],
            yerr=[group["rate"] - group["ci_low"], group["ci_high"] - group["rate"]],
            fmt="o",
            capsize=3,
            label=None if name is None else f"{hue}={name}",
        )
    ax.set_xticks(range(len(categories)), categories)
    ax.set_xlabel(x)
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel(f"{what} (95 % Wilson)")
    if hue is not None:
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def png(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes (any backend: the figure needs no pyplot)."""
    buffer = BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def show(fig: Figure) -> None:
    """Display a figure in a notebook as an embedded PNG."""
    from IPython.display import Image, display

    display(Image(png(fig)))  # type: ignore[no-untyped-call]
