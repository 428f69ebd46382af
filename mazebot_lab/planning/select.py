"""Choosing the planner routine a run uses from its planner config."""

from __future__ import annotations

import difflib
from collections.abc import Callable
from pathlib import Path

from mazebot_lab.config.schema import PlannerConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.planning.adjacency import PlanFn
from mazebot_lab.planning.builtin import bfs, dijkstra, make_astar
from mazebot_lab.planning.student import load_entry

_BUILTIN: dict[str, Callable[[int], PlanFn]] = {
    "bfs": lambda width: bfs,
    "dijkstra": lambda width: dijkstra,
    "astar": make_astar,
}
PLANNER_NAMES = (*_BUILTIN, "student")


def get_planner(cfg: PlannerConfig, width: int, base_dir: Path) -> PlanFn:
    """The routine for ``cfg.name``; ``width`` (cells) serves A*, ``base_dir`` a student file."""
    if cfg.name in _BUILTIN:
        return _BUILTIN[cfg.name](width)
    if cfg.name == "student":
        if not cfg.entry:
            raise ConfigError(
                "planner=student needs planner.entry=PATH.py:function or module:function"
            )
        return load_entry(cfg.entry, base_dir)
    close = difflib.get_close_matches(cfg.name, PLANNER_NAMES, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ConfigError(
        f"unknown planner {cfg.name!r}: expected one of {', '.join(PLANNER_NAMES)}{hint}"
    )
