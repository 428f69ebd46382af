"""A sweep's configs composed once per choice of config groups, not once per job (the
sweeper in hydra_plugins/mazebot_lab_launchers hands it to every launcher).

Hydra composes every job of a sweep from scratch: it reads and merges the 22 YAML files and
the typed schemas again for each (about half a second here, more than a lab3 run). Most
sweeps vary values only (``seed=range(100)``, ``robot.mass_kg=0.4,0.5``, a sensitivity
study's points): every one of their jobs starts from the same composition. ``SweepConfigs``
wraps the sweep's config loader and, for a job whose overrides beyond its config-group
choices are plain value assignments (``key=value`` of a key that is not a config group),
composes the group choices once, then gives each job a copy with its values applied the
way Hydra applies them (``ConfigLoaderImpl._apply_overrides_to_config``) and the job's
bookkeeping (``hydra.overrides.task``, ``hydra.job.override_dirname``) as Hydra writes it.
Every other job (``+key``, ``~key``, ``++key``, hydra keys, group choices alone) is
composed by Hydra itself. Where the command's own overrides are the group choices of the
jobs and the swept values (``maze=lab3 'seed=range(40)'``), the base is not composed at
all: it is the sweep's own composition, which Hydra made from the same files and hydra
overrides before the sweep began. tests/test_sweep_compose.py checks that every path gives
the config Hydra composes.
"""

from __future__ import annotations

import copy
import pickle
from collections.abc import Sequence
from typing import Any

from hydra._internal.config_loader_impl import ConfigLoaderImpl, get_overrides_dirname
from hydra.core.config_loader import ConfigLoader
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override, OverrideType, ValueType
from hydra.types import HydraContext
from omegaconf import DictConfig, OmegaConf

# The compositions, per process: a worker process of the joblib launcher gets the loader
# pickled with each job, and its jobs share the compositions it made for the earlier ones.
# (Here, not in hydra_plugins: Hydra's plugin scan runs those modules again for each job.)
# Each is kept pickled: a job's copy is the composition unpickled, a fifth of the time of
# OmegaConf's deep copy (a pickled config is a whole one: Hydra's joblib launcher sends them).
# A composition that will not pickle (a typed node whose class Hydra's plugin scan has
# defined again since) is kept as it is and deep-copied.
_BASES: dict[tuple[Any, ...], bytes | DictConfig] = {}


def cached_context(hydra_context: HydraContext) -> HydraContext:
    """``hydra_context`` with its config loader wrapped in ``SweepConfigs``: a sweeper hands
    it to its launcher, and every job is composed through the cache."""
    return HydraContext(
        config_loader=SweepConfigs(hydra_context.config_loader),  # type: ignore[arg-type]
        callbacks=hydra_context.callbacks,
    )


def _record_overrides(cfg: DictConfig, overrides: list[Override]) -> None:
    """The task's overrides as Hydra records them in a composition it made of them
    (``hydra.overrides.task``, ``hydra.job.override_dirname``)."""
    cfg.hydra.overrides.task = [o.input_line for o in overrides]
    dirname = cfg.hydra.job.config.override_dirname
    cfg.hydra.job.override_dirname = get_overrides_dirname(
        overrides=overrides,
        kv_sep=dirname.kv_sep,
        item_sep=dirname.item_sep,
        exclude_keys=dirname.exclude_keys,
    )


class SweepConfigs:
    """A config loader that composes a sweep's jobs from a cached composition where it can;
    everything but ``load_sweep_config`` is the wrapped loader's."""

    def __init__(self, inner: ConfigLoader) -> None:
        self.inner = inner
        self._parser = OverridesParser.create()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def __getstate__(self) -> dict[str, Any]:
        return {"inner": self.inner}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["inner"])  # type: ignore[misc]

    def load_sweep_config(
        self, master_config: DictConfig, sweep_overrides: list[str]
    ) -> DictConfig:
        plan = self._plan(master_config, sweep_overrides)
        if plan is None:  # +key, ~key, a hydra key, group choices alone: Hydra composes it
            return self.inner.load_sweep_config(master_config, list(sweep_overrides))
        parsed, values, key = plan
        base = self._base(master_config, key)
        cfg = pickle.loads(base) if isinstance(base, bytes) else copy.deepcopy(base)
        ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
        _record_overrides(cfg, parsed)  # each an assignment of a key that is not Hydra's
        OmegaConf.copy_cache(from_config=master_config, to_config=cfg)
        return cfg

    def warm(self, master_config: DictConfig, job_overrides: Sequence[Sequence[str]]) -> int:
        """Make now, in this process, each base these jobs will be copied from (a launcher
        that forks its workers calls it first, so they share the compositions instead of
        each making its own); how many it made. A job whose config does not compose is
        left to its own composition, which reports it."""
        made = 0
        for overrides in job_overrides:
            try:
                plan = self._plan(master_config, list(overrides))
                if plan is not None and plan[2] not in _BASES:
                    self._base(master_config, plan[2])
                    made += 1
            except Exception:
                continue
        return made

    def _plan(
        self, master_config: DictConfig, sweep_overrides: list[str]
    ) -> tuple[list[Override], list[Override], tuple[Any, ...]] | None:
        """A job's overrides, its value assignments and the key of the base it is copied
        from; None when Hydra composes the job itself."""
        parsed = self._parser.parse_overrides(list(sweep_overrides))
        values: list[Override] = []
        choices: list[str] = []
        for override in parsed:
            if not self._assignment(override):
                return None
            if self._is_group(override):
                choices.append(str(override.input_line))
            else:
                values.append(override)
        if not values:
            return None
        key = (
            id(type(self.inner)),
            tuple(str(p) for p in self.inner.get_search_path().get_path()),
            master_config.hydra.job.config_name,
            tuple(OmegaConf.to_container(master_config.hydra.overrides.hydra)),  # type: ignore[arg-type]
            tuple(choices),
        )
        return parsed, values, key

    def _base(self, master_config: DictConfig, key: tuple[Any, ...]) -> bytes | DictConfig:
        """The composition of the group choices in ``key`` (its last part), made once: the
        sweep's own composition where it is the same one (``_master_is_base``)."""
        base = _BASES.get(key)
        if base is None:
            choices = list(key[-1])
            if self._master_is_base(master_config, choices):
                composed = self._as_base(master_config, choices)
            else:
                composed = self.inner.load_sweep_config(master_config, choices)
            try:
                base = pickle.dumps(composed, protocol=pickle.HIGHEST_PROTOCOL)
            except (pickle.PicklingError, TypeError, AttributeError):
                base = composed
            _BASES[key] = base
        return base

    def _master_is_base(self, master_config: DictConfig, choices: list[str]) -> bool:
        """Whether the sweep's composition is the base of the jobs with these group choices.

        Hydra composes the sweep's config from the command's overrides leaving the swept
        ones out, and a base from the sweep's hydra overrides and the group choices. The two
        are one composition when the command's other overrides are these group choices and
        nothing else (``maze=lab3 'seed=range(40)'``): the same files with the same hydra
        overrides applied, in the same order. They differ only in the overrides Hydra
        records (``hydra.overrides.task``, ``hydra.job.override_dirname``), which
        ``_as_base`` writes as Hydra does, and where a config-group default is left missing
        (the sweep's composition leaves it out, a job's fails): then Hydra composes it.
        """
        choices_seen = master_config.hydra.runtime.choices
        if any(OmegaConf.is_missing(choices_seen, group) for group in choices_seen):
            return False
        task = self._parser.parse_overrides(list(master_config.hydra.overrides.task))
        fixed = [o for o in task if not o.is_sweep_override()]
        job = self._parser.parse_overrides(choices)  # a job's group choices (``_plan``)

        def chosen(overrides: list[Override]) -> list[tuple[str, str]]:
            return sorted((o.get_key_element(), o.get_value_element_as_str()) for o in overrides)

        # (a fixed value, ``+key`` or ``~key`` of the command is none of the job's choices)
        return chosen(fixed) == chosen(job)

    def _as_base(self, master_config: DictConfig, choices: list[str]) -> DictConfig:
        """A copy of the sweep's composition as Hydra composes the base of ``choices``."""
        try:  # a fifth of OmegaConf's deep copy, as for the jobs' copies
            cfg: DictConfig = pickle.loads(
                pickle.dumps(master_config, protocol=pickle.HIGHEST_PROTOCOL)
            )
        except (pickle.PicklingError, TypeError, AttributeError):
            cfg = copy.deepcopy(master_config)
        _record_overrides(cfg, self._parser.parse_overrides(choices))
        return cfg

    @staticmethod
    def _assignment(override: Override) -> bool:
        """``key=value``: a group choice (it decides which files make up the config) or a
        plain value, as ``_is_group`` tells."""
        return (
            override.type == OverrideType.CHANGE
            and override.package is None
            and override.value_type == ValueType.ELEMENT
            and not override.is_hydra_override()
        )

    def _is_group(self, override: Override) -> bool:
        group = override.key_or_group.replace(".", "/")
        repository = self.inner.repository  # type: ignore[attr-defined]
        return bool(repository.group_exists(group))
