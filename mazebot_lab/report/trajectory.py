"""trajectory.png: the maze, the start and the target, the planned path(s), the true
trajectory, borders, collisions, and where and why the run ended."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from mazebot_lab.geometry import Cell, Pose, cell_centre_m
from mazebot_lab.maze.draw import draw_maze, draw_path
from mazebot_lab.maze.model import Maze

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def plot_trajectory(
    path: Path,
    maze: Maze,
    plans: Sequence[Sequence[Cell]],
    trajectory: Sequence[Pose] = (),
    borders: Sequence[Pose] = (),
    collisions: Sequence[tuple[float, float]] = (),
    title: str = "",
    start: Cell | None = None,
    target: Cell | None = None,
    ended: str = "",
    trajectory_label: str = "true trajectory",
) -> None:
    """``ended``: why the run ended (its outcome and reason), marked at the last pose.

    The figure with the maze drawn is made once per maze in a process and kept (a sweep's
    jobs draw the same maze): each picture adds its own lines, markers, title and legend,
    saves, and takes them off again. tests/test_report.py holds a picture drawn on a kept
    figure to the one drawn on a new figure, byte for byte.
    """
    fig, ax = _maze_figure(maze)
    added_before = set(ax.get_children())
    try:
        for i, cells in enumerate(plans):
            first = i == 0
            draw_path(
                ax,
                cells,
                color="tab:green" if first else "tab:orange",
                linestyle="--",
                linewidth=1.5,
                alpha=0.8,
                label="planned path" if first else ("replanned" if i == 1 else None),
            )
        if trajectory:
            ax.plot(
                [p.x_m for p in trajectory],
                [p.y_m for p in trajectory],
                color="tab:red",
                linewidth=1.2,
                label=trajectory_label,
            )
        if borders:
            ax.scatter(
                [p.x_m for p in borders],
                [p.y_m for p in borders],
                marker="|",
                s=60,
                color="black",
                zorder=5,
                label="border detected",
            )
        if collisions:
            ax.scatter(
                [c[0] for c in collisions],
                [c[1] for c in collisions],
                marker="x",
                s=60,
                color="magenta",
                zorder=6,
                label="collision",
            )
        if start is not None:
            x, y = cell_centre_m(start)
            ax.scatter([x], [y], marker="s", s=140, facecolor="none", edgecolor="tab:green",
                       linewidth=2, zorder=7, label=f"start {list(start)}")  # fmt: skip
        if target is not None:
            x, y = cell_centre_m(target)
            ax.scatter([x], [y], marker="*", s=220, color="gold", edgecolor="black",
                       zorder=7, label=f"target {list(target)}")  # fmt: skip
        if trajectory and ended:
            last = trajectory[-1]
            ax.scatter([last.x_m], [last.y_m], marker="X", s=120, color="black", zorder=8,
                       label="ended here")  # fmt: skip
        ax.set_title(f"{title}\n{ended}" if ended else title, fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
        # zlib level 1: a file about half as large again, 20 ms less encoding (16x16)
        fig.savefig(path, dpi=110, pil_kwargs={"compress_level": 1})
    except BaseException:
        _forget(fig)  # a figure left half drawn is not kept
        raise
    else:
        for artist in set(ax.get_children()) - added_before:
            artist.remove()
        ax.set_title("")


# Figures with a maze drawn, newest last, by the maze's name and walls.
_KEPT: dict[tuple[object, ...], tuple[Figure, Axes]] = {}
KEEP_FIGURES = 4


def _maze_figure(maze: Maze) -> tuple[Figure, Axes]:
    key = (maze.name, maze.width, maze.height, maze.h_walls.tobytes(), maze.v_walls.tobytes())
    kept = _KEPT.pop(key, None)
    if kept is None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        size = max(4.0, min(10.0, 0.6 * max(maze.width, maze.height)))
        width = size + 2.5  # room for the legend beside the maze
        fig, ax = plt.subplots(figsize=(width, size))
        # Fixed margins (inches: tick labels and axis label left and below, two title lines
        # above): a tight layout would draw the whole figure once more just to measure it.
        fig.subplots_adjust(
            left=0.75 / width, right=(size + 0.1) / width, bottom=0.6 / size, top=1 - 0.6 / size
        )
        draw_maze(ax, maze)
        ax.set_xlabel("x (m, east)")
        ax.set_ylabel("y (m, north)")
        kept = (fig, ax)
        # pyplot lets go of it: only this cache holds it
        plt.close(fig)
    _KEPT[key] = kept
    while len(_KEPT) > KEEP_FIGURES:
        _KEPT.pop(next(iter(_KEPT)))
    return kept


def _forget(fig: Figure) -> None:
    for key, (kept, _) in list(_KEPT.items()):
        if kept is fig:
            del _KEPT[key]
