"""The sweeper of mazebot_lab sweeps: Hydra's basic sweeper, except that a job whose config
cannot be composed is recorded as a failed job (its directory, ``.hydra/overrides.yaml`` and
a ``summary.json`` with outcome ``error``) and the sweep goes on, whatever the launcher.
Hydra only instantiates plugins that live under ``hydra_plugins``."""

from __future__ import annotations

import shutil
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from hydra.core.utils import JobReturn
from hydra.plugins.launcher import Launcher
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig

from mazebot_lab.config.build import config_errors, one_line
from mazebot_lab.config.store import path_safe
from mazebot_lab.errors import BadInputError
from mazebot_lab.summary import SUMMARY_FILE, Summary
from mazebot_lab.sweep import hydra_files
from mazebot_lab.sweep.aggregate import job_dirs
from mazebot_lab.sweep.compose_cache import cached_context


class RecordingLauncher(Launcher):
    """Wraps the configured launcher. It first launches the whole batch as it is: composing a
    job's config costs a few tenths of a second, and checking every job first (as Hydra's
    own sweeper does) would do that twice per job, serially in this process. Only when a
    job's config fails to compose does it check each job, launch the good ones that have
    not run yet in runs of consecutive ones (so every job keeps its number) and record the bad
    ones. A job has run when its directory holds a summary.json written since the sweep
    began (every job writes one, whatever happens to it)."""

    def __init__(self, inner: Launcher, hydra_context: HydraContext, config: DictConfig) -> None:
        self.inner = inner
        self.hydra_context = hydra_context
        self.config = config
        self.began_s = time.time()

    def setup(self, **kwargs: Any) -> None:  # the inner launcher is set up already
        return None

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        try:
            return self.inner.launch(job_overrides, initial_job_idx)
        except config_errors():
            pass  # some job does not compose: find it, record it, launch the others
        return self._launch_checked(job_overrides, initial_job_idx)

    def _launch_checked(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        runs: list[JobReturn] = []
        batch: list[Sequence[str]] = []
        batch_start = initial_job_idx
        for k, overrides in enumerate(job_overrides):
            idx = initial_job_idx + k
            if self._has_run(overrides, idx):
                if batch:
                    runs.extend(self.inner.launch(batch, batch_start))
                    batch = []
                continue
            error = self._composition_error(overrides)
            if error is None:
                if not batch:
                    batch_start = idx
                batch.append(overrides)
                continue
            if batch:
                runs.extend(self.inner.launch(batch, batch_start))
                batch = []
            self._record(overrides, idx, error)
        if batch:
            runs.extend(self.inner.launch(batch, batch_start))
        return runs

    def _composition_error(self, overrides: Sequence[str]) -> str | None:
        try:
            self.hydra_context.config_loader.load_sweep_config(self.config, list(overrides))
        except config_errors() as exc:
            return one_line(exc)
        return None

    def _job_dir(self, overrides: Sequence[str], idx: int) -> Path:
        """The directory Hydra gives the job (hydra.sweep.subdir in conf/config.yaml)."""
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        return sweep_dir / f"{idx}_{path_safe(','.join(sorted(overrides)))}"

    def _has_run(self, overrides: Sequence[str], idx: int) -> bool:
        summary = self._job_dir(overrides, idx) / "summary.json"
        try:
            return summary.stat().st_mtime >= self.began_s
        except OSError:
            return False

    def _record(self, overrides: Sequence[str], idx: int, error: str) -> None:
        job_dir = self._job_dir(overrides, idx)
        (job_dir / ".hydra").mkdir(parents=True, exist_ok=True)
        (job_dir / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(list(overrides)))
        Summary(outcome="error", error=error).write(job_dir)
        print(f"job {idx}: error: {error} -> {job_dir}")


class MazebotBasicSweeper(Sweeper):
    """Hydra's basic sweeper, recording the jobs that do not compose instead of stopping.

    It holds a basic sweeper rather than subclassing it, and imports it only when built:
    Hydra's plugin scan executes its core plugin modules again, rebinding their classes, and
    a class from before the scan no longer matches its own module.
    """

    def __init__(self, max_batch_size: int | None = None, params: Any = None) -> None:
        from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

        self.inner = BasicSweeper(max_batch_size=max_batch_size, params=params)

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        inner = self.inner
        hydra_files.install()  # every job's .hydra files through libyaml
        hydra_context = cached_context(hydra_context)  # every job composed through the cache
        inner.setup(hydra_context=hydra_context, task_function=task_function, config=config)
        assert inner.launcher is not None
        inner.launcher = RecordingLauncher(inner.launcher, hydra_context, config)
        # the recording launcher checks each job and records the bad ones
        inner.validate_batch_is_legal = _no_check  # type: ignore[method-assign]

    def sweep(self, arguments: list[str]) -> Any:
        config = self.inner.config
        assert config is not None
        sweep_dir = Path(str(config.hydra.sweep.dir))
        held = sorted(sweep_dir.glob(f"*/{SUMMARY_FILE}")) if sweep_dir.is_dir() else []
        if held and config.get("overwrite") is not True:
            raise BadInputError(
                f"sweep directory '{sweep_dir}' already holds runs ({held[0].parent.name}, "
                f"...): pass overwrite=true to replace them, or choose another hydra.sweep.dir"
            )
        if held:  # the old sweep's jobs go, or its rows would join the new table
            for job_dir in job_dirs(sweep_dir):
                shutil.rmtree(job_dir)
        return self.inner.sweep(arguments)


def _no_check(batch: Sequence[Sequence[str]]) -> None:
    return None
