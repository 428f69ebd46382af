"""The run config as the command line composes it (the YAML under conf/ gives its values:
the schema's MISSING fields have none of their own)."""

from __future__ import annotations

from hydra import compose, initialize_config_module

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register


def compose_run(overrides: list[str] | None = None) -> RunConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=list(overrides or [])))
