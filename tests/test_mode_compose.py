"""The command's first composition (Hydra.get_mode's) is the run's or the sweep's when the two
are the same composition: the config Hydra's second composition gives, the same errors, and
one composition fewer (mazebot_lab/config/mode_compose.py)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_config_search_path
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from hydra.types import RunMode
from omegaconf import OmegaConf

from mazebot_lab.config import mode_compose
from mazebot_lab.config.store import register


@pytest.fixture
def hydra(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[Hydra, list[Any]]]:
    """A Hydra as the command line makes it, with mode_compose installed, and the
    compositions it makes (their run modes)."""
    register()
    mode_compose.install()
    made: list[Any] = []
    impl = ConfigLoaderImpl._load_configuration_impl

    def counted(self: ConfigLoaderImpl, *args: Any, **kwargs: Any) -> Any:
        made.append(kwargs.get("run_mode"))
        return impl(self, *args, **kwargs)

    monkeypatch.setattr(ConfigLoaderImpl, "_load_configuration_impl", counted)
    GlobalHydra.instance().clear()
    search_path = create_config_search_path("pkg://mazebot_lab.conf")
    yield Hydra.create_main_hydra2(task_name="mazebot_lab", config_search_path=search_path), made
    GlobalHydra.instance().clear()


def second(hydra: Hydra, overrides: list[str], run_mode: RunMode) -> Any:
    """What Hydra's _run_app composes after get_mode: hydra.mode added when no config set it."""
    mode = hydra.get_mode(config_name="config", overrides=overrides)
    if mode is None:
        overrides = [*overrides, f"hydra.mode={run_mode.name}"]
    return hydra.compose_config("config", overrides, run_mode=run_mode), overrides


def hydras_own(hydra: Hydra, overrides: list[str], run_mode: RunMode) -> str:
    loader = hydra.config_loader
    cfg = loader._load_configuration_impl(  # type: ignore[attr-defined]
        config_name="config", overrides=overrides, run_mode=run_mode
    )
    return OmegaConf.to_yaml(cfg)


@pytest.mark.parametrize(
    ("overrides", "run_mode"),
    [
        (["maze=lab3", "seed=3", "lighting=sunlight"], RunMode.RUN),
        (["maze=lab5", "robot.mass_kg=0.4"], RunMode.MULTIRUN),  # -m with nothing swept
        (["maze=lab3", "seed=range(4)", "lighting=dark,sunlight"], RunMode.MULTIRUN),
        (["+experiment=lighting_study"], RunMode.MULTIRUN),  # a study: the sweep in its config
        (["hydra.mode=MULTIRUN", "seed=range(2)"], RunMode.MULTIRUN),  # a sweep without -m
    ],
)
def test_the_command_composes_once_what_hydra_composes_twice(
    hydra: tuple[Hydra, list[Any]], overrides: list[str], run_mode: RunMode
) -> None:
    app, made = hydra
    cfg, used = second(app, overrides, run_mode)
    assert len(made) == 1  # get_mode's alone
    assert OmegaConf.to_yaml(cfg) == hydras_own(app, used, run_mode)


def test_a_sweep_override_without_multirun_is_refused_as_hydra_refuses_it(
    hydra: tuple[Hydra, list[Any]],
) -> None:
    app, made = hydra
    with pytest.raises(ConfigCompositionException, match="Ambiguous value for argument"):
        second(app, ["seed=1,2"], RunMode.RUN)
    assert made == [RunMode.MULTIRUN, RunMode.RUN]  # a sweep's composition is not a run's


def test_sweeping_hydra_s_own_config_is_refused_as_hydra_refuses_it(
    hydra: tuple[Hydra, list[Any]],
) -> None:
    app, _ = hydra
    with pytest.raises(ConfigCompositionException, match="Sweeping over Hydra's configuration"):
        second(app, ["hydra.job.chdir=true,false"], RunMode.MULTIRUN)


def test_other_overrides_and_later_compositions_are_hydra_s_own(
    hydra: tuple[Hydra, list[Any]],
) -> None:
    app, made = hydra
    assert app.get_mode(config_name="config", overrides=["seed=1"]) is None
    cfg = app.compose_config("config", ["seed=2", "hydra.mode=RUN"], run_mode=RunMode.RUN)
    assert cfg.seed == 2 and len(made) == 2
    again = app.compose_config("config", ["seed=1", "hydra.mode=RUN"], run_mode=RunMode.RUN)
    assert again.seed == 1 and len(made) == 3  # get_mode's was held for the next one only
