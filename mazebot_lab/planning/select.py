"""Choosing the planner routine a run uses from its planner config."""

from __future__ import annotations

import difflib
import shlex
from collections.abc import Callable
from pathlib import Path

from mazebot_lab.config.schema import PlannerConfig, PlannerName
from mazebot_lab.errors import ConfigError
from mazebot_lab.planning.adjacency import PlanFn
from mazebot_lab.planning.builtin import bfs, dijkstra, make_astar
from mazebot_lab.planning.limits import Limits
from mazebot_lab.planning.process import ProcessPlanner, StudentPlanner

_BUILTIN: dict[str, Callable[[int], PlanFn]] = {
    "bfs": lambda width: bfs,
    "dijkstra": lambda width: dijkstra,
    "astar": make_astar,
}
PLANNER_NAMES = tuple(name.value for name in PlannerName)


def get_planner(
    cfg: PlannerConfig, width: int, base_dir: Path, output_dir: Path | None = None
) -> PlanFn:
    """The routine for ``cfg.name``; ``width`` (cells) serves A* and the planner protocol,
    ``base_dir`` is where a student's file or a program is found and runs; what a student's
    or a program's planner prints goes into ``output_dir`` (planner_output.txt)."""
    if cfg.name in _BUILTIN:
        return _BUILTIN[cfg.name](width)
    limits = Limits(cfg.timeout_s, cfg.memory_limit_mb)
    if cfg.name == "student":
        if not cfg.entry:
            raise ConfigError(
                "planner=student needs planner.entry=PATH.py:function or module:function"
            )
        return StudentPlanner(cfg.entry, cfg.sparse, width, limits, base_dir, output_dir)
    if cfg.name == "process":
        try:
            argv = shlex.split(cfg.command or "")
        except ValueError as exc:
            raise ConfigError(f"planner.command={cfg.command!r} cannot be split: {exc}") from None
        if not argv:
            raise ConfigError("planner=process needs planner.command='PROGRAM ARGS'")
        return ProcessPlanner(argv, width, limits, base_dir, output_dir, f"planner {argv[0]!r}")
    close = difflib.get_close_matches(cfg.name, PLANNER_NAMES, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ConfigError(
        f"unknown planner {cfg.name!r}: expected one of {', '.join(PLANNER_NAMES)}{hint}"
    )
