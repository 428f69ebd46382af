"""trajectory.png: the maze, the planned path(s), the true trajectory, borders, collisions."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mazebot_lab.geometry import Cell, Pose
from mazebot_lab.maze.draw import draw_maze, draw_path
from mazebot_lab.maze.model import Maze


def plot_trajectory(
    path: Path,
    maze: Maze,
    plans: Sequence[Sequence[Cell]],
    trajectory: Sequence[Pose] = (),
    borders: Sequence[Pose] = (),
    collisions: Sequence[tuple[float, float]] = (),
    title: str = "",
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    size = max(4.0, min(10.0, 0.6 * max(maze.width, maze.height)))
    fig, ax = plt.subplots(figsize=(size + 2.5, size))  # room for the legend beside it
    try:
        draw_maze(ax, maze)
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
                label="true trajectory",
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
        ax.set_title(title)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
