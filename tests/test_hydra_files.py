"""Hydra's job files through libyaml (mazebot_lab/sweep/hydra_files.py): the same text as
Hydra's own ``OmegaConf.to_yaml``, for the configs a run and a sweep job write."""

from __future__ import annotations

from pathlib import Path

import hydra.core.utils as hydra_utils
import pytest
from composed import every_group_option
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

from mazebot_lab.config.store import register
from mazebot_lab.sweep import hydra_files

# every option of every config group a run picks, and a few runs that mix them
CHOICES = [
    *every_group_option(),
    ["maze=lab3", "lighting=sunlight", "seed=7"],
    ["controller=paper", "robot.mass_kg=0.45", "planner=astar"],
    ["maze=lab3", "sensors.reflectance.mode=on_and_off", "task.target=[2,2]"],
]


def test_choices_cover_the_groups() -> None:
    assert len(CHOICES) > 30


@pytest.mark.parametrize("overrides", CHOICES, ids=lambda o: ",".join(o))
def test_job_files_have_omegaconfs_text(overrides: list[str], tmp_path: Path) -> None:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    task = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
    for name, node in [
        ("config.yaml", task),
        ("hydra.yaml", OmegaConf.create({"hydra": cfg.hydra})),
        ("overrides.yaml", cfg.hydra.overrides.task),
    ]:
        hydra_files.save_config(node, name, tmp_path / ".hydra")
        written = (tmp_path / ".hydra" / name).read_text(encoding="utf-8")
        assert written == OmegaConf.to_yaml(node), name


def test_text_with_strings_that_read_as_other_things() -> None:
    node = OmegaConf.create(
        {"a": "1.5", "b": "true", "c": "null", "d": "héllo", "e": [1, "2", None], "f": "${a}",
         "g": "a: b", "h": "", "i": "~", "j": "0x1F", "k": "1e3", "l": "multi\nline"}
    )  # fmt: skip
    assert hydra_files.omegaconf_yaml(node) == OmegaConf.to_yaml(node)


def test_install_replaces_hydras_writer_once_and_only_that_one() -> None:
    assert hydra_files.install()
    assert hydra_utils._save_config is hydra_files.save_config
    assert hydra_files.install()  # again: nothing changes


def test_install_leaves_a_different_hydra_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    def other(cfg: object, path: Path) -> None:  # a Hydra whose writer takes other arguments
        return None

    monkeypatch.setattr(hydra_utils, "_save_config", other)
    assert not hydra_files.install()
    assert hydra_utils._save_config is other
