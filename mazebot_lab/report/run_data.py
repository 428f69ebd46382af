"""One run as the analyses see it: its summary, its logged config, its maze and its topics."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.loader import load_log, require_mazebot_log
from mazebot_lab.logs.topics import MAZE, META_CONFIG
from mazebot_lab.maze.model import Maze

LOG_FILE = "run.mcap"
SUMMARY_FILE = "summary.json"


@dataclass(frozen=True)
class RunData:
    run_dir: Path
    summary: dict[str, Any]
    config: dict[str, Any]  # the whole composed config the run was made with
    maze: Maze
    topics: dict[str, pd.DataFrame]

    def topic(self, name: str) -> pd.DataFrame:
        """A topic's table (index ``t_s``), empty if the log has no such topic."""
        return self.topics.get(name, pd.DataFrame(index=pd.Index([], name="t_s")))

    def sensor_x_m(self, prefix: str = "side_") -> float:
        """How far ahead of the body centre the sensors named ``prefix*`` sit (m, mean)."""
        mounts = [m for m in self.config["robot"]["sensors"] if m["name"].startswith(prefix)]
        if not mounts:
            raise BadInputError(f"the logged robot config has no sensor named {prefix}*")
        return float(np.mean([m["x_m"] for m in mounts]))


def read_summary(run_dir: Path) -> dict[str, Any]:
    path = run_dir / SUMMARY_FILE
    try:
        summary = json.loads(path.read_text())
    except FileNotFoundError:
        raise BadInputError(f"'{run_dir}' is not a run directory (no {SUMMARY_FILE})") from None
    except json.JSONDecodeError as exc:
        raise BadInputError(f"'{path}' is not valid JSON: {exc}") from None
    if not isinstance(summary, dict):
        raise BadInputError(f"'{path}' holds no summary object")
    return summary


def maze_from_log(record: pd.Series) -> Maze:
    """The maze of a ``/maze`` message (its layout as logged)."""
    start = record.get("start")
    return Maze(
        width=int(record["width"]),
        height=int(record["height"]),
        h_walls=np.array(record["h_walls"], dtype=bool),
        v_walls=np.array(record["v_walls"], dtype=bool),
        name=str(record["name"]),
        start=None if start is None else (int(start[0]), int(start[1])),
        goals=tuple((int(g[0]), int(g[1])) for g in record["goals"]),
    )


def load_run(run_dir: Path) -> RunData:
    """Read a run directory: summary.json and run.mcap (BadInputError if the log is missing;
    a run killed before it wrote its summary has only the log, and an empty summary)."""
    log = run_dir / LOG_FILE
    summary = read_summary(run_dir) if (run_dir / SUMMARY_FILE).exists() or not log.exists() else {}
    if not log.exists():
        raise BadInputError(
            f"run '{run_dir}' has no {LOG_FILE} (outcome {summary.get('outcome')!r}): "
            "only driven, recorded runs have logs to analyse"
        )
    metadata = require_mazebot_log(log)
    config = yaml.safe_load(metadata.get(META_CONFIG, "")) or {}
    topics = load_log(log)
    maze_table = topics.get(MAZE)
    if maze_table is None or maze_table.empty:
        raise BadInputError(f"log '{log}' has no {MAZE} message")
    return RunData(run_dir, summary, config, maze_from_log(maze_table.iloc[0]), topics)
