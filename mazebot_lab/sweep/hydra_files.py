"""Hydra's job files (``.hydra/config.yaml``, ``hydra.yaml``, ``overrides.yaml``) written
through libyaml.

Hydra writes the three files of every job with ``OmegaConf.to_yaml``, whose pure-Python YAML
emitter costs about 60 ms a job here (a whole lab3 run costs about 250 ms). ``install`` has
Hydra write the same text through libyaml (``config.build.omegaconf_yaml``, about a third of
the time). It replaces ``hydra.core.utils._save_config``, the one function Hydra writes those
files with, and only when that function is the one it was written against (Hydra 1.3's
``_save_config(cfg, filename, output_dir)``); tests/test_hydra_files.py holds the text to
OmegaConf's. The command line (``mazebot_lab.app``) and the project's sweeper install it, so
a joblib worker has it before its first job.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import hydra.core.utils as hydra_utils
from omegaconf import DictConfig

from mazebot_lab.config.build import omegaconf_yaml

__all__ = ["install", "omegaconf_yaml", "save_config"]

_HYDRAS_PARAMETERS = ["cfg", "filename", "output_dir"]


def save_config(cfg: DictConfig, filename: str, output_dir: Path) -> None:
    """``hydra.core.utils._save_config``: ``cfg`` as YAML in ``output_dir / filename``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    with open(str(output_dir / filename), "w", encoding="utf-8") as file:
        file.write(omegaconf_yaml(cfg))


def install() -> bool:
    """Have Hydra write its job files with ``save_config``; False (Hydra's own left in
    place) if Hydra's function is not the one this replaces."""
    current = hydra_utils._save_config
    if current is save_config:
        return True
    if list(inspect.signature(current).parameters) != _HYDRAS_PARAMETERS:
        return False
    hydra_utils._save_config = save_config
    return True
