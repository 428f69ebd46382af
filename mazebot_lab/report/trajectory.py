"""trajectory.png: the maze, the start and the target, the planned path(s), the true
trajectory, borders, collisions, and where and why the run ended."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from operator import attrgetter
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mazebot_lab.geometry import Cell, Pose, cell_centre_m
from mazebot_lab.maze.draw import draw_maze, draw_path
from mazebot_lab.maze.model import Maze
from mazebot_lab.report.png import write_png

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend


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

    The figure with the maze drawn is made once per maze in a process and kept, with its
    pixels (a sweep's jobs draw the same maze): each picture adds its own lines, markers,
    title and legend, draws only them over the maze's pixels, saves, and takes them off
    again. tests/test_report.py holds each picture to the one ``savefig`` draws whole, pixel
    for pixel (with its dpi and Software text), and a picture drawn on a kept figure to the
    one drawn on a new figure, byte for byte.
    """
    kept = _maze_figure(maze)
    fig, ax = kept.fig, kept.ax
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
        _save(kept, path)
    except BaseException:
        _forget(fig)  # a figure left half drawn is not kept
        raise
    else:
        for artist in set(ax.get_children()) - kept.static:
            artist.remove()
        ax.set_title("")


DPI = 110
# The PNG: matplotlib's pixels with the Up row filter and zlib at level 1 (report/png.py),
# with the Software text matplotlib's imsave writes.
SOFTWARE = "Matplotlib version{}, https://matplotlib.org/"


@dataclass
class _KeptFigure:
    """A figure with a maze drawn, and its pixels as drawn with nothing else on it."""

    fig: Figure
    ax: Axes
    static: set[Artist]  # the maze, the axes and their labels
    background: object  # the canvas's pixels of the static artists alone
    # the legend's pixels, by its labels (they say which artists it shows, and each
    # label's style is fixed above)
    legends: dict[tuple[str, ...], object] = field(default_factory=dict)


def _save(kept: _KeptFigure, path: Path) -> None:
    """The picture ``savefig`` draws (report/png.py writes its pixels), drawing only what
    was added to the kept figure.

    The static artists' pixels are put back, then the added ones and the title are drawn
    over them in the order ``Axes.draw`` draws them (by zorder, in the order they were
    added). That is the order a whole draw gives: every static artist the added ones come
    before in a whole draw (the axis and its spines, zorder 2.5, after the lines, zorder
    2) lies outside the axes, where the added artists, clipped to the axes, do not reach.
    """
    from matplotlib import __version__

    fig, ax = kept.fig, kept.ax
    canvas = fig.canvas
    canvas.restore_region(kept.background)  # type: ignore[attr-defined]
    renderer = canvas.get_renderer()  # type: ignore[attr-defined]
    ax._update_title_position(renderer)  # type: ignore[attr-defined]  # as Axes.draw does
    added = [a for a in ax.get_children() if a not in kept.static or a is ax.title]
    legend = ax.get_legend()
    for artist in sorted(added, key=attrgetter("zorder")):
        if artist is legend:
            _draw_legend(kept, legend, renderer)
        else:
            artist.draw(renderer)
    pixels = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]
    write_png(path, pixels, fig.dpi, SOFTWARE.format(__version__))


KEEP_LEGENDS = 32
LEGEND_BLEED_PX = 3  # the frame's line and its antialiasing, beyond the legend's extent


def _draw_legend(kept: _KeptFigure, legend: Legend, renderer: RendererAgg) -> None:
    """The legend, beside the axes on the figure's plain background: its pixels the same
    wherever it is drawn, so they are drawn once for each set of labels and then copied.
    Nothing else is drawn there (the added artists are clipped to the axes, the title is
    above them)."""
    key = tuple(text.get_text() for text in legend.get_texts())
    region = kept.legends.get(key)
    if region is not None:
        renderer.restore_region(region)  # type: ignore[no-untyped-call]
        return
    legend.draw(renderer)
    extent = legend.get_window_extent(renderer).padded(LEGEND_BLEED_PX)
    kept.legends[key] = renderer.copy_from_bbox(extent)
    while len(kept.legends) > KEEP_LEGENDS:
        kept.legends.pop(next(iter(kept.legends)))


# Figures with a maze drawn, newest last, by the maze's name and walls.
_KEPT: dict[tuple[object, ...], _KeptFigure] = {}
KEEP_FIGURES = 4


def _maze_figure(maze: Maze) -> _KeptFigure:
    key = (maze.name, maze.width, maze.height, maze.h_walls.tobytes(), maze.v_walls.tobytes())
    kept = _KEPT.pop(key, None)
    if kept is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        size = max(4.0, min(10.0, 0.6 * max(maze.width, maze.height)))
        width = size + 2.5  # room for the legend beside the maze
        # not pyplot's: only this cache holds it
        fig = Figure(figsize=(width, size), dpi=DPI)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        # Fixed margins (inches: tick labels and axis label left and below, two title lines
        # above): a tight layout would draw the whole figure once more just to measure it.
        fig.subplots_adjust(
            left=0.75 / width, right=(size + 0.1) / width, bottom=0.6 / size, top=1 - 0.6 / size
        )
        draw_maze(ax, maze)
        ax.set_xlabel("x (m, east)")
        ax.set_ylabel("y (m, north)")
        fig.canvas.draw()
        background = fig.canvas.copy_from_bbox(fig.bbox)  # type: ignore[attr-defined]
        kept = _KeptFigure(fig, ax, set(ax.get_children()), background)
    _KEPT[key] = kept
    while len(_KEPT) > KEEP_FIGURES:
        _KEPT.pop(next(iter(_KEPT)))
    return kept


def _forget(fig: Figure) -> None:
    for key, kept in list(_KEPT.items()):
        if kept.fig is fig:
            del _KEPT[key]
