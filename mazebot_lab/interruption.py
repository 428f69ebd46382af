"""A run stopped by SIGINT or SIGTERM: its summary says so, and how far the log got."""

from __future__ import annotations

import signal
from pathlib import Path

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import load_topic, read_info
from mazebot_lab.logs.topics import REFLECTANCE, TRUTH_POSE
from mazebot_lab.summary import Summary


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def mark_interrupted(summary: Summary, signum: int, log_path: Path | None) -> None:
    """Outcome interrupted; sim time, frames and the last true cell from the (closed) log."""
    summary.outcome = "interrupted"
    summary.reason = f"stopped by {signal_name(signum)}"
    if log_path is None or not log_path.is_file():
        return
    try:
        info = read_info(log_path)
        poses = load_topic(log_path, TRUTH_POSE) if TRUTH_POSE in info.topics else None
    except LogError:
        return  # the log is unreadable: the summary says only that the run was stopped
    summary.frames = info.topics.get(REFLECTANCE, 0)
    if info.end_ns is not None:
        summary.sim_time_s = round((info.end_ns - info.epoch_ns) / 1e9, 6)
    if poses is not None and len(poses) and {"cell_x", "cell_y"} <= set(poses.columns):
        summary.final_cell = [int(poses["cell_x"].iloc[-1]), int(poses["cell_y"].iloc[-1])]
