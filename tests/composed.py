"""The run config as the command line composes it (the YAML under conf/ gives its values:
the schema's MISSING fields have none of their own)."""

from __future__ import annotations

from pathlib import Path

from mazebot_lab.config.compose import compose_run

__all__ = ["compose_run", "every_group_option"]

CONF = Path(__file__).resolve().parents[1] / "conf"


def every_group_option() -> list[list[str]]:
    """Every option of every config group a run picks (an experiment is a sweep of these),
    one override each."""
    return [
        [f"{group.name}={option.stem}"]
        for group in sorted(CONF.iterdir())
        if group.is_dir() and group.name not in ("hydra", "experiment", "__pycache__")
        for option in sorted(group.glob("*.yaml"))
    ]
