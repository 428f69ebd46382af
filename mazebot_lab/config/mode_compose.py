"""The command's first composition, used twice.

Before a command's task runs, Hydra composes the primary config twice: once to read
``hydra.mode`` (``Hydra.get_mode``: a config may make itself a sweep), then again for the
run or the sweep (``Hydra.run``, ``Hydra.multirun``), from the same config name and
overrides, in the same process. Each composition costs about half a second here, a lab3
run's time twice over. ``install`` makes the second the first's result wherever the two are
the same composition:

- with no sweep override, ``get_mode`` composes as a single run does; when that composes,
  no default was left missing and nothing is swept, so a run's composition and a sweep's
  are this one (Hydra composes both alike but for leaving a missing default out of a
  sweep's), and either takes it;
- otherwise ``get_mode`` composes as Hydra's does (a sweep's composition), and only a
  sweep's takes it.

When no config sets ``hydra.mode``, Hydra adds ``hydra.mode=RUN`` (or ``MULTIRUN``) to the
second composition's overrides: it is applied to the first's as Hydra applies a value
override, last.

The second call still checks the sweep overrides as Hydra's does (the same errors), and
takes the composition only once: every later one (a sweep's jobs) is Hydra's own.
``tests/test_mode_compose.py`` holds the result to Hydra's second composition.
"""

from __future__ import annotations

from typing import Any

from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.hydra import Hydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.types import RunMode
from omegaconf import DictConfig

__all__ = ["install"]

# The composition get_mode made, until the next one takes it: (loader, config name,
# overrides, the overrides parsed, config, whether a single run may take it).
_held: list[tuple[Any, str | None, tuple[str, ...], list[Override], DictConfig, bool]] = []


def install() -> bool:
    """Patch Hydra's ``get_mode`` and its loader's ``load_configuration``; False if they
    already were."""
    if getattr(Hydra.get_mode, "_composes_once", False):
        return False
    load = ConfigLoaderImpl.load_configuration
    parser = OverridesParser.create()

    def get_mode(self: Hydra, config_name: str | None, overrides: list[str]) -> Any:
        loader = self.config_loader
        _held.clear()

        def compose(run_mode: RunMode) -> DictConfig | None:
            """The composition, held for the next one; None if it fails (as Hydra's get_mode:
            the run's or the sweep's own composition then says what is wrong)."""
            try:
                cfg = load(
                    loader,  # type: ignore[arg-type]
                    config_name=config_name,
                    overrides=overrides,
                    run_mode=run_mode,
                    validate_sweep_overrides=False,
                )
            except Exception:
                return None
            run_may_take = run_mode == RunMode.RUN
            _held.append((loader, config_name, tuple(overrides), parsed, cfg, run_may_take))
            return cfg

        try:
            parsed = parser.parse_overrides(overrides=overrides)
        except Exception:
            return None
        cfg = None
        if not any(o.is_sweep_override() for o in parsed):
            cfg = compose(RunMode.RUN)  # None for a missing default, say: composed as Hydra does
        if cfg is None:
            cfg = compose(RunMode.MULTIRUN)
        return None if cfg is None else cfg.hydra.mode

    def load_configuration(
        self: ConfigLoaderImpl,
        config_name: str | None,
        overrides: list[str],
        run_mode: RunMode,
        from_shell: bool = True,
        validate_sweep_overrides: bool = True,
    ) -> DictConfig:
        if _held:
            loader, name, held_overrides, held_parsed, cfg, run_may_take = _held.pop()
            n = len(held_overrides)
            extra = tuple(overrides[n:])  # Hydra adds hydra.mode=... when no config sets it
            same = (
                loader is self
                and name == config_name
                and tuple(overrides[:n]) == held_overrides
                and extra in ((), (f"hydra.mode={run_mode.name}",))
            )
            if same and (run_mode == RunMode.MULTIRUN or run_may_take):
                mode = parser.parse_overrides(overrides=list(extra))
                if validate_sweep_overrides:
                    ConfigLoaderImpl.validate_sweep_overrides_legal(
                        overrides=held_parsed + mode, run_mode=run_mode, from_shell=from_shell
                    )
                if mode:  # applied last, as Hydra applies a value override
                    ConfigLoaderImpl._apply_overrides_to_config(mode, cfg)
                    cfg.hydra.overrides.hydra.append(extra[0])
                return cfg
        return load(self, config_name, overrides, run_mode, from_shell, validate_sweep_overrides)

    get_mode._composes_once = True  # type: ignore[attr-defined]
    Hydra.get_mode = get_mode  # type: ignore[method-assign]
    ConfigLoaderImpl.load_configuration = load_configuration  # type: ignore[method-assign]
    return True
