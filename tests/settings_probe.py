"""Run a short closed-loop drive in-process and digest its log: the dead-settings probe."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose, initialize_config_module
from mcap.reader import make_reader

from mazebot_lab.backends.sim import drive_sim
from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import resolve_task
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.maze.load import load_maze
from mazebot_lab.robot.tables import ControlTables

ROOT = Path(__file__).resolve().parents[1]


def composed(overrides: list[str]) -> RunConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=overrides))


def log_digest(cfg: RunConfig, log: Path) -> str:
    """Drive ``cfg`` into ``log`` and hash every message (topic, time, data) it holds."""
    maze = load_maze(cfg.maze, ROOT, cfg.camera)
    task = resolve_task(maze, cfg.maze, cfg.task)
    planner = RoutePlanner(maze, cfg.planner, ROOT)
    tables = ControlTables.from_config(cfg.controller)
    with Recorder(log, {}) as recorder:
        drive_sim(maze, cfg, task, planner, tables, np.random.default_rng(cfg.seed), recorder)
    digest = hashlib.sha256()
    with log.open("rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            digest.update(channel.topic.encode())
            digest.update(message.log_time.to_bytes(8, "little"))
            digest.update(message.data)
    return digest.hexdigest()


def numeric_leaves(node: Any, path: str) -> Iterator[tuple[str, float | int]]:
    """Every int or float (not bool) below ``node``, as (dotted path, value)."""
    if dataclasses.is_dataclass(node):
        for f in dataclasses.fields(node):
            yield from numeric_leaves(getattr(node, f.name), f"{path}.{f.name}")
    elif isinstance(node, list):
        for i, item in enumerate(node):
            yield from numeric_leaves(item, f"{path}[{i}]")
    elif isinstance(node, dict):
        for key, item in node.items():
            yield from numeric_leaves(item, f"{path}.{key}")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, node


def with_value(cfg: RunConfig, path: str, value: float | int) -> RunConfig:
    """A copy of ``cfg`` with the leaf at ``path`` (as numeric_leaves names it) set."""
    changed = copy.deepcopy(cfg)
    parts = path.replace("[", ".[").split(".")
    node: Any = changed
    for part in parts[:-1]:
        node = (
            node[int(part[1:-1])]
            if part.startswith("[")
            else (node[part] if isinstance(node, dict) else getattr(node, part))
        )
    last = parts[-1]
    if last.startswith("["):
        node[int(last[1:-1])] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        setattr(node, last, value)
    return changed
