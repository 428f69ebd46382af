"""Hydra callbacks of a sweep: progress as jobs finish, the results table when it ends."""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from mazebot_lab.sweep.aggregate import RESULTS_CSV, write_results
from mazebot_lab.sweep.bar import SweepBar, WorkerStreams, bar_is_shown
from mazebot_lab.sweep.progress import sweep_progress, write_total

# Sweepers whose jobs are the product of the sweep lists (Hydra's basic one and ours).
BASIC_SWEEPERS = (
    "hydra._internal.core_plugins.basic_sweeper.BasicSweeper",
    "hydra_plugins.mazebot_lab_launchers.MazebotBasicSweeper",
)


@dataclass(frozen=True)
class SweepErrors:
    """A sweep some of whose jobs could not run (outcome ``error``)."""

    errors: int
    jobs: int
    table: Path

    def __str__(self) -> str:
        return (
            f"{self.errors} of {self.jobs} sweep jobs could not run (outcome error); "
            f"their errors are in {self.table}"
        )


# The sweeps of this process whose jobs errored, for the command's exit status: Hydra turns a
# callback's exception into a warning, so it cannot be raised from here.
ERRORED_SWEEPS: list[SweepErrors] = []


class AggregateResults(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        results = write_results(sweep_dir)
        done = dict(sorted(results.outcomes.items(), key=lambda kv: -kv[1]))
        print(f"sweep: {results.jobs} jobs {done} -> {sweep_dir / RESULTS_CSV}")
        errors = int(done.get("error", 0))
        if errors:
            ERRORED_SWEEPS.append(SweepErrors(errors, results.jobs, sweep_dir / RESULTS_CSV))


def sweep_job_count(sweeper_params: dict[str, str], task_overrides: Iterable[str]) -> int | None:
    """How many jobs Hydra's basic sweeper makes of these overrides: the product of the sweep
    lengths, a command-line key replacing the same key of ``hydra.sweeper.params``.

    None when that is not known before the sweep (a ``glob`` needs the config loader).
    """
    parser = OverridesParser.create()
    lines = [f"{key}={value}" for key, value in sweeper_params.items()] + list(task_overrides)
    lengths: dict[str, int] = {}
    for override in parser.parse_overrides(lines):
        key = override.get_key_element()
        if not override.is_sweep_override():
            lengths[key] = 1
            continue
        try:
            lengths[key] = sum(1 for _ in override.sweep_string_iterator())
        except HydraException:
            return None
    return math.prod(lengths.values())


def logging_is_off(hydra_cfg: DictConfig) -> bool:
    """Hydra's or the job's logging configured to say nothing below a warning (for example
    ``hydra/hydra_logging=disabled`` or ``hydra/job_logging=disabled``)."""
    for name in ("hydra_logging", "job_logging"):
        level = OmegaConf.select(hydra_cfg, f"{name}.root.level", default=None)
        if level is None:
            continue
        number = logging.getLevelName(level) if isinstance(level, str) else level
        if isinstance(number, int) and number > logging.INFO:
            return True
    return False


# The bars of this process's sweeps, by sweep directory: not on the callback, which the joblib
# launcher pickles into every job it sends to a worker.
_BARS: dict[str, SweepBar] = {}
_WORKER_STREAMS = WorkerStreams()


def leave_bars_to_parent() -> None:
    """In a worker forked from the sweep's process (``hydra/launcher=pool``): the bars shown
    there stay its own, and this process's jobs write their lines as a joblib worker's do."""
    for bar in _BARS.values():
        bar.forget()
    _BARS.clear()


class SweepProgress(Callback):
    """Prints ``[done/total] n reached (rate %)`` each time a sweep job ends, and on a
    terminal shows a bar of the jobs finished (mazebot_lab.sweep.bar).

    The total is written into the sweep directory at the start, and the count is read from
    the job directories, because jobs end in other processes (joblib) or on other machines.
    """

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        hydra_cfg = config.hydra
        total = None
        if hydra_cfg.sweeper.get("_target_") in BASIC_SWEEPERS:
            params_cfg = hydra_cfg.sweeper.get("params")
            params = {} if params_cfg is None else OmegaConf.to_container(params_cfg, resolve=True)
            assert isinstance(params, dict)
            overrides = OmegaConf.to_container(hydra_cfg.overrides.task)
            assert isinstance(overrides, list)
            total = sweep_job_count(
                {str(k): str(v) for k, v in params.items()}, map(str, overrides)
            )
        sweep_dir = Path(hydra_cfg.sweep.dir)
        write_total(sweep_dir, total)
        print(
            f"sweep: {total if total is not None else 'an unknown number of'} jobs -> {sweep_dir}"
        )
        if not logging_is_off(hydra_cfg):
            _BARS[str(sweep_dir)] = SweepBar(sweep_dir, total)

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        in_worker = str(Path(config.hydra.sweep.dir)) not in _BARS
        if config.hydra.mode == RunMode.MULTIRUN and bar_is_shown() and in_worker:
            _WORKER_STREAMS.enter()

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        _WORKER_STREAMS.exit()
        if config.hydra.mode != RunMode.MULTIRUN or bar_is_shown():
            return  # the bar writes the lines
        print(sweep_progress(Path(config.hydra.sweep.dir)).line(), flush=True)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        bar = _BARS.pop(str(Path(config.hydra.sweep.dir)), None)
        if bar is not None:
            bar.close()
