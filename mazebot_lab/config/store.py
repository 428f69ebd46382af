"""Registers the schemas with Hydra's ConfigStore: each group's in ``schema/<group>``."""

from __future__ import annotations

from hydra.core.config_store import ConfigStore

from mazebot_lab.config.schema import GROUPS, RunConfig


def register() -> None:
    cs = ConfigStore.instance()
    cs.store(name="run_schema", node=RunConfig)
    for group, schema in GROUPS.items():
        cs.store(group=f"schema/{group}", name="base", node=schema)
