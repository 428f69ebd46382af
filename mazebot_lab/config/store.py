"""Registers the schemas with Hydra's ConfigStore (each group's in ``schema/<group>``), the
project's plugins, and the config files' loader (``yaml_load``: libyaml)."""

from __future__ import annotations

import re
from dataclasses import dataclass

from hydra._internal.core_plugins.basic_sweeper import BasicSweeperConf
from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from mazebot_lab.config import yaml_load
from mazebot_lab.config.schema import GROUPS, RunConfig


def path_safe(text: str, max_len: int = 120) -> str:
    """A job's overrides as one directory name: no separators, no '..', bounded length."""
    safe = re.sub(r"[^A-Za-z0-9=,._+-]+", "_", text).replace("..", "_")
    return safe[:max_len] or "job"


_PLUGINS = "hydra_plugins.mazebot_lab_launchers"


@dataclass
class RecordingSweeperConf(BasicSweeperConf):
    """Hydra's basic sweeper; leaves jobs that do not compose to the recording launchers."""

    _target_: str = f"{_PLUGINS}.MazebotBasicSweeper"


def register() -> None:
    yaml_load.install()  # every composition after this reads its files through libyaml
    if not OmegaConf.has_resolver("path_safe"):
        OmegaConf.register_new_resolver("path_safe", path_safe)
    cs = ConfigStore.instance()
    cs.store(name="run_schema", node=RunConfig)
    cs.store(group="hydra/sweeper", name="mazebot_basic", node=RecordingSweeperConf)
    # Hydra finds plugins by walking the hydra_plugins namespace, which an editable install's
    # import hook does not list: register the sweeper by hand (imported here: it imports us).
    from hydra.core.plugins import Plugins

    from hydra_plugins.mazebot_lab_launchers import MazebotBasicSweeper
    from hydra_plugins.mazebot_lab_launchers.design import MazebotDesignSweeper
    from hydra_plugins.mazebot_lab_launchers.pool import PoolLauncher  # stores its config

    plugins = Plugins.instance()
    if f"{_PLUGINS}.MazebotBasicSweeper" not in plugins.class_name_to_class:
        plugins.register(MazebotBasicSweeper)
    if f"{_PLUGINS}.design.MazebotDesignSweeper" not in plugins.class_name_to_class:
        plugins.register(MazebotDesignSweeper)
    if f"{_PLUGINS}.pool.PoolLauncher" not in plugins.class_name_to_class:
        plugins.register(PoolLauncher)
    for group, schema in GROUPS.items():
        cs.store(group=f"schema/{group}", name="base", node=schema)
