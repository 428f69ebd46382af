"""``python -m mazebot_lab.replay RUN.mcap``: does the controller make the recorded decisions again?

The log's frames and received link messages go to a controller built from the log's own
config, changed by ``--set KEY=VALUE`` (say another Table 4). Exit status 0 when every tick
agrees, 1 when some differ (the first is shown), 2 for a bad file or argument (one
``error: ...`` line). ``--controller python|firmware`` replays through that implementation
(the firmware's control core built for the host), whichever the log ran. ``--plot
OUT.png`` draws the recorded trajectory with the differing ticks marked.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mazebot_lab.backends.replay import ReplayReport, maze_from_layout, replay_log
from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import load_log
from mazebot_lab.logs.recorder import git_commit
from mazebot_lab.logs.topics import CAMERA_POSE, MAZE, TRUTH_POSE
from mazebot_lab.robot.tables import IMPLEMENTATIONS

EXIT_AGREED, EXIT_DIVERGED, EXIT_BAD_INPUT = 0, 1, 2
UNKNOWN_OUTCOME = "unknown (not in the log, and no summary.json beside it)"


def describe(report: ReplayReport) -> str:
    """The replay's result in a few lines."""
    changed = f" with {' '.join(report.overrides)}" if report.overrides else ""
    part = " (truncated log: its whole ticks)" if report.truncated else ""
    head = (
        f"{report.path}: replayed {report.ticks} ticks{part}{changed} through the "
        f"{report.implementation} controller; "
        f"recorded outcome {report.recorded_outcome or UNKNOWN_OUTCOME}"
    )
    first = report.first_divergence
    if first is None:
        return f"{head}\nagreed: the controller made every recorded decision again"
    fields = ", ".join(f"{name} {n}" for name, n in report.field_counts.items())
    lines = [
        head,
        f"diverged on {report.diverged_ticks} of {report.ticks} ticks (ticks per field: {fields})",
        f"first divergence: {first.describe()}",
    ]
    now = git_commit()
    if report.recorded_commit and now and report.recorded_commit != now and not report.overrides:
        lines.append(
            f"note: recorded at commit {report.recorded_commit[:12]}, replayed at {now[:12]}"
        )
    return "\n".join(lines)


def plot_replay(report: ReplayReport, out_path: Path) -> None:
    """The maze, the recorded trajectory and a mark at every tick that differed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mazebot_lab.maze.draw import draw_maze

    topics = load_log(report.path, (MAZE, TRUTH_POSE, CAMERA_POSE))
    if MAZE not in topics or not len(topics[MAZE]):
        raise LogError(f"log {str(report.path)!r} has no {MAZE} topic to draw the maze from")
    maze = maze_from_layout(topics[MAZE].iloc[0].to_dict())
    poses = topics.get(TRUTH_POSE, topics.get(CAMERA_POSE))
    size = max(4.0, min(10.0, 0.6 * max(maze.width, maze.height)))
    fig, ax = plt.subplots(figsize=(size + 2.5, size))  # room for the legend on the right
    try:
        draw_maze(ax, maze)
        if poses is not None and len(poses):
            xs_m, ys_m = poses["x_m"].to_numpy(), poses["y_m"].to_numpy()
            ax.plot(xs_m, ys_m, color="tab:red", linewidth=1.2, label="recorded trajectory")
            times_s = np.array([d.t_s for d in report.divergences])
            if len(times_s):
                # The pose logged at (or just before) each differing tick.
                at = np.clip(np.searchsorted(poses.index.to_numpy(), times_s, "right") - 1, 0, None)
                ax.scatter(
                    xs_m[at],
                    ys_m[at],
                    marker="o",
                    s=24,
                    facecolors="none",
                    edgecolors="tab:blue",
                    zorder=5,
                    label=f"differing ticks ({len(times_s)})",
                )
        verdict = "agreed" if report.agreed else f"diverged on {report.diverged_ticks} ticks"
        ax.set_title(f"replay of {report.path}: {verdict}", fontsize=9)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
        fig.tight_layout()
        fig.savefig(out_path, dpi=110)
    finally:
        plt.close(fig)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.replay", description=__doc__)
    parser.add_argument("log", type=Path, metavar="RUN.mcap")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change the logged config for the replay, e.g. "
        "'controller.linear.table=[[KD,KD,KD,KD],[KD,KD,KD,KD],[KD,KD,KD,KD],[KD,KD,KD,KD]]'",
    )
    parser.add_argument(
        "--controller",
        choices=IMPLEMENTATIONS,
        help="the implementation to replay through (default: the one the log ran)",
    )
    parser.add_argument("--plot", type=Path, metavar="OUT.png", help="draw the trajectory")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        report = replay_log(args.log, args.overrides, args.controller)
        if args.plot is not None:
            plot_replay(report, args.plot)
    except BadInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:  # e.g. the plot's directory does not exist
        where = f"{e.filename}: " if e.filename else ""
        print(f"error: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(describe(report))
    return EXIT_AGREED if report.agreed else EXIT_DIVERGED


if __name__ == "__main__":
    sys.exit(main())
