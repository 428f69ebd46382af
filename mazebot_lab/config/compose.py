"""The run config composed as the command line composes it, for tools that are not the app
(calibration scripts, the camera's command line, tests): the YAML under conf/ gives every
value; the schema's MISSING fields have none of their own."""

from __future__ import annotations

from collections.abc import Sequence

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register


def compose_run(overrides: Sequence[str] = ()) -> RunConfig:
    """``config.yaml`` with ``overrides`` (``lighting=sunlight``, ``robot.mass_kg=0.5``),
    validated; Hydra's and OmegaConf's errors name the bad key or value."""
    from hydra import compose, initialize_config_module

    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=list(overrides)))
