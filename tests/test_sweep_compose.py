"""A sweep's jobs composed from a cached composition (hydra_plugins' SweepConfigs) are the
configs Hydra itself composes for them, field for field, hydra node included."""

from __future__ import annotations

import pickle
from collections.abc import Iterator
from typing import Any

import pytest
from hydra import initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from mazebot_lab.config.store import register
from mazebot_lab.sweep import compose_cache
from mazebot_lab.sweep.compose_cache import SweepConfigs

JOBS = [
    ["seed=3"],
    ["maze=lab1", "seed=4"],
    ["seed=2", "maze=lab2"],
    ["robot.mass_kg=0.45", "sensors.reflectance.n_rays=7", "seed=1"],
    ["maze=file", "maze.path=/mazes/some.txt", "seed=0"],
    ["lighting=sunlight", "sensors.reflectance.mode=on_and_off"],
    ["controller=paper", "controller.heading_baseline_m=0.1"],
    ["task.target=[1,2]", "task.start=[0,0]", "dry_run=true"],
    ["maze=lab5"],  # a group choice alone: Hydra composes it
    ["+experiment=paper_results", "seed=9"],  # an added key: Hydra composes it
    ["seed=5", "backend.link.loss_rate=0.01", "planner=bfs", "landmarks=type_b"],
]


@pytest.fixture(scope="module")
def loaders() -> Iterator[tuple[Any, SweepConfigs, DictConfig]]:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        loader = GlobalHydra.instance().config_loader()
        master = loader.load_configuration(
            "config", overrides=["hydra.sweep.dir=/tmp/sweep"], run_mode=RunMode.MULTIRUN
        )
        yield loader, SweepConfigs(loader), master


def plain(cfg: DictConfig) -> Any:
    return OmegaConf.to_container(cfg, resolve=False)


def count_compositions(loader: Any, monkeypatch: pytest.MonkeyPatch) -> list[list[str]]:
    """The overrides of every composition Hydra's loader makes from now on, in order."""
    composed: list[list[str]] = []
    inner = loader.load_sweep_config

    def counted(master_config: DictConfig, overrides: list[str]) -> DictConfig:
        composed.append(list(overrides))
        return inner(master_config, overrides)

    monkeypatch.setattr(loader, "load_sweep_config", counted)
    return composed


@pytest.mark.parametrize("overrides", JOBS, ids=lambda o: ",".join(o))
def test_a_cached_job_config_is_hydras(
    loaders: tuple[Any, SweepConfigs, DictConfig], overrides: list[str]
) -> None:
    loader, cached, master = loaders
    hydras = loader.load_sweep_config(master, list(overrides))
    for _ in range(2):  # composing, then from the cache
        ours = cached.load_sweep_config(master, list(overrides))
        assert plain(ours) == plain(hydras)
        assert OmegaConf.is_struct(ours) == OmegaConf.is_struct(hydras)
        assert OmegaConf.is_readonly(ours.hydra) == OmegaConf.is_readonly(hydras.hydra)
        ours.seed = 12345  # a job's copy is its own: the cache is not changed
    again = cached.load_sweep_config(master, list(overrides))
    assert plain(again) == plain(hydras)


def test_the_value_jobs_of_a_sweep_share_one_composition(
    loaders: tuple[Any, SweepConfigs, DictConfig],
) -> None:
    _, _, master = loaders
    compose_cache._BASES.clear()
    cached = SweepConfigs(GlobalHydra.instance().config_loader())
    for seed in range(5):
        cached.load_sweep_config(master, ["maze=lab2", f"seed={seed}", "robot.mass_kg=0.5"])
    cached.load_sweep_config(master, ["maze=lab3", "seed=0"])
    assert len(compose_cache._BASES) == 2
    # pickled with each job for a worker process, it uses the process's compositions
    copy = pickle.loads(pickle.dumps(cached))
    copy.load_sweep_config(master, ["maze=lab3", "seed=1"])
    assert len(compose_cache._BASES) == 2


def test_a_bad_value_fails_as_hydras_does(loaders: tuple[Any, SweepConfigs, DictConfig]) -> None:
    loader, cached, master = loaders
    with pytest.raises(ConfigCompositionException) as hydras:
        loader.load_sweep_config(master, ["seed=abc"])
    with pytest.raises(ConfigCompositionException) as ours:
        cached.load_sweep_config(master, ["seed=abc"])
    assert str(ours.value) == str(hydras.value)
    assert str(ours.value.__cause__) == str(hydras.value.__cause__)


def test_warm_composes_each_base_once_before_the_jobs_and_nothing_after(
    loaders: tuple[Any, SweepConfigs, DictConfig], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A forking launcher's ``warm``: every base the jobs need composed in the sweep's process
    (a bad job left to its own composition), so the jobs compose nothing, and are Hydra's."""
    loader, _, master = loaders
    compose_cache._BASES.clear()
    cached = SweepConfigs(loader)
    jobs = [*JOBS, ["robot.mass_kg=oops", "seed=1"], ["maze=nosuch", "seed=1"]]
    inner = loader.load_sweep_config
    composed = count_compositions(loader, monkeypatch)
    made = cached.warm(master, jobs)
    # the distinct group choices of the value jobs: none (seed=3's, and the bad value's: the
    # sweep's own composition, not composed again), lab1, lab2, file, sunlight, paper,
    # bfs + type_b; and maze=nosuch tried, which fails
    assert made == 7
    assert composed[-1] == ["maze=nosuch"] and len(composed) == 7
    assert [] not in composed
    for overrides in JOBS:
        if cached._plan(master, list(overrides)) is None:
            continue  # Hydra composes it, warm or not
        before = len(composed)
        ours = cached.load_sweep_config(master, list(overrides))
        assert len(composed) == before
        assert plain(ours) == plain(inner(master, list(overrides)))
    with pytest.raises(ConfigCompositionException):
        cached.load_sweep_config(master, ["maze=nosuch", "seed=1"])


# Sweep command lines, and whether their jobs' base is the sweep's own composition.
SWEEPS = [
    (["maze=lab3", "seed=range(3)", "hydra/launcher=pool", "hydra.sweep.dir=/tmp/s"], True),
    (["hydra.sweep.dir=/tmp/x", "maze=lab2", "hydra/launcher=basic", "seed=1,2"], True),
    (["lighting=sunlight", "maze=lab3", "robot.mass_kg=0.4,0.5"], True),
    (["seed=range(2)", "hydra.job.config.override_dirname.exclude_keys=[seed]"], True),
    (["maze=lab3,lab5", "seed=1,2"], False),  # a group swept: each maze its own
    (["maze=lab3", "dry_run=true", "seed=1,2"], False),  # a value the sweep's config holds
    (["+experiment=paper_results", "seed=1,2"], False),
]


@pytest.mark.parametrize(("command", "own"), SWEEPS, ids=lambda c: str(c))
def test_a_job_copied_from_the_sweeps_own_composition_is_hydras(
    loaders: tuple[Any, SweepConfigs, DictConfig],
    monkeypatch: pytest.MonkeyPatch,
    command: list[str],
    own: bool,
) -> None:
    """Where the sweep's composition is its jobs' base, no job composes anything, and each
    is the config Hydra composes for it; elsewhere Hydra composes the base."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    loader = loaders[0]
    master = loader.load_configuration(
        "config", overrides=[*command, "hydra.mode=MULTIRUN"], run_mode=RunMode.MULTIRUN
    )
    task = [o for o in command if not o.startswith("hydra")]
    (jobs,) = BasicSweeper.split_arguments(OverridesParser.create().parse_overrides(task), None)
    compose_cache._BASES.clear()
    cached = SweepConfigs(loader)
    inner = loader.load_sweep_config
    composed = count_compositions(loader, monkeypatch)
    for job in jobs:
        ours = cached.load_sweep_config(master, list(job))
        hydras = inner(master, list(job))
        assert plain(ours) == plain(hydras)
        assert OmegaConf.is_struct(ours) == OmegaConf.is_struct(hydras)
        assert OmegaConf.is_readonly(ours.hydra) == OmegaConf.is_readonly(hydras.hydra)
        ours.seed = 12345  # a job's copy is its own: neither the cache nor the sweep's changes
    assert master.seed != 12345
    assert (composed == []) == own
