"""A RunConfig again from the YAML a log keeps in its metadata, with dotlist overrides."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from mazebot_lab.config.build import one_line
from mazebot_lab.config.ranges import check_ranges
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError

# Keys added to the config since logs were first recorded, each with the value a log made
# before it existed was recorded under (older logs' configs lack them).
_ADDED_SINCE = {("backend", "log_compression"): "zstd"}


def _with_added_keys(data: dict[str, Any]) -> dict[str, Any]:
    for (section, key), value in _ADDED_SINCE.items():
        part = data.get(section)
        if isinstance(part, dict) and key not in part:
            data[section] = {**part, key: value}
    return data


def run_config_from_yaml(text: str, overrides: Sequence[str] = ()) -> RunConfig:
    """The config in ``text`` (``to_yaml``'s output) checked against the schema, with
    ``overrides`` such as ``controller.front_stop_us=40`` applied; ConfigError naming the
    bad key or value."""
    for item in overrides:
        if "=" not in item or not item.split("=", 1)[0].strip():
            raise ConfigError(f"override {item!r} is not KEY=VALUE")
    try:
        data = yaml.safe_load(text)
        if not isinstance(data, dict):
            raise ConfigError(f"config YAML holds a {type(data).__name__}, not a mapping")
        logged = OmegaConf.create(_with_added_keys(data))
        merged = OmegaConf.merge(OmegaConf.structured(RunConfig), logged)
        if overrides:
            merged = OmegaConf.merge(merged, OmegaConf.from_dotlist(list(overrides)))
        cfg = OmegaConf.to_object(merged)
    except (OmegaConfBaseException, yaml.YAMLError, ValueError) as e:
        raise ConfigError(one_line(e)) from None
    if not isinstance(cfg, RunConfig):
        raise ConfigError(f"config is a {type(cfg).__name__}, expected RunConfig")
    check_ranges(cfg)
    return cfg
