"""A sweep whose config leaves a config-group default missing: the sweep's own composition
leaves the group out, a job's fails, so the job's base is not the sweep's composition and
the job fails as Hydra's does."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from hydra.types import RunMode

from mazebot_lab.config.store import register
from mazebot_lab.sweep import compose_cache
from mazebot_lab.sweep.compose_cache import SweepConfigs


def test_a_job_of_a_config_with_a_missing_default_fails_as_hydras(tmp_path: Path) -> None:
    register()  # the package's plugins and schemas, as the other tests' Hydra sees them
    (tmp_path / "g").mkdir()
    (tmp_path / "config.yaml").write_text("defaults:\n  - g: ???\n  - _self_\nx: 1\n")
    (tmp_path / "g" / "a.yaml").write_text("y: 2\n")
    with initialize_config_dir(str(tmp_path), version_base="1.3"):
        loader = GlobalHydra.instance().config_loader()
        master = loader.load_configuration("config", overrides=["x=3,4"], run_mode=RunMode.MULTIRUN)
        compose_cache._BASES.clear()
        with pytest.raises(ConfigCompositionException) as hydras:
            loader.load_sweep_config(master, ["x=3"])
        with pytest.raises(ConfigCompositionException) as ours:
            SweepConfigs(loader).load_sweep_config(master, ["x=3"])
        assert str(ours.value) == str(hydras.value)
        assert "g" in str(ours.value)
        # a job that chooses the group composes, as Hydra's does
        assert SweepConfigs(loader).load_sweep_config(master, ["g=a", "x=3"]).g.y == 2
    compose_cache._BASES.clear()
