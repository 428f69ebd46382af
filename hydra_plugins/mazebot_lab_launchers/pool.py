"""The pool launcher (``hydra/launcher=pool``): a sweep's jobs on worker processes forked
from the sweep's own process, one per core.

Hydra's joblib launcher sends every job its whole context (the sweep's config, the config
loader, Hydra's global state, about 250 KB) and gets the job's two configs back, pickled
both ways, and its workers start afresh and import the package; on a lab3 sweep that costs
about as much per job as the run itself. Forked workers start with everything the sweep's
process holds (the package imported, Hydra's state, the sweep's composition cache): a job is
sent as its number and overrides, and comes back as its status and return value (its configs
are in its ``.hydra`` directory, as with every launcher). Each worker runs its jobs as the
joblib launcher's workers do (``execute_job``: the job's config composed, its number and id
set, Hydra's ``run_job``), so callbacks, job directories and ``.hydra`` files are the same.

Fork is POSIX's: where the platform has no fork start method, the launcher says so and
names the joblib launcher instead.
"""

from __future__ import annotations

import gc
import logging
import multiprocessing
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, configure_log, filter_overrides, run_job, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict

from mazebot_lab.errors import BadInputError

log = logging.getLogger(__name__)


@dataclass
class PoolLauncherConf:
    _target_: str = "hydra_plugins.mazebot_lab_launchers.pool.PoolLauncher"
    # worker processes; -1: one per core (never more than the batch's jobs)
    n_jobs: int = -1


ConfigStore.instance().store(
    group="hydra/launcher", name="pool", node=PoolLauncherConf, provider="mazebot_lab"
)

# The launch under way, for the forked workers (they start with a copy of it).
_LAUNCH: list[PoolLauncher] = []


class PoolLauncher(Launcher):
    def __init__(self, n_jobs: int = -1) -> None:
        if n_jobs == 0 or n_jobs < -1:
            raise BadInputError(
                f"hydra.launcher.n_jobs={n_jobs} must be a number of workers, or -1 for one "
                "per core"
            )
        self.n_jobs = n_jobs
        self.config: DictConfig | None = None
        self.task_function: TaskFunction | None = None
        self.hydra_context: HydraContext | None = None

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.config = config
        self.task_function = task_function
        self.hydra_context = hydra_context

    def workers(self, jobs: int) -> int:
        cores = os.cpu_count() or 1
        return max(1, min(jobs, cores if self.n_jobs == -1 else self.n_jobs))

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        assert self.config is not None and self.hydra_context is not None
        if "fork" not in multiprocessing.get_all_start_methods():
            raise BadInputError(
                "hydra/launcher=pool forks its workers, which this platform cannot: use "
                "hydra/launcher=joblib"
            )
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        workers = self.workers(len(job_overrides))
        log.info(f"Pool({workers} forked workers) is launching {len(job_overrides)} jobs")
        log.info(f"Launching jobs, sweep output dir : {sweep_dir}")
        for idx, overrides in enumerate(job_overrides):
            log.info("\t#{} : {}".format(idx, " ".join(filter_overrides(overrides))))
        loader = self.hydra_context.config_loader
        if hasattr(loader, "warm"):  # the sweep's compositions, made once for every worker
            loader.warm(self.config, job_overrides)
        _LAUNCH[:] = [self]
        # What the sweep's process holds moves out of the collector's reach before the fork
        # (Python's gc.freeze, made for this): the workers' collections do not walk it, nor
        # write to its pages, which then stay shared with the sweep's process.
        gc.freeze()
        try:
            context = multiprocessing.get_context("fork")
            with ProcessPoolExecutor(workers, mp_context=context, initializer=_in_worker) as pool:
                futures = [
                    pool.submit(_execute, initial_job_idx + k, list(overrides))
                    for k, overrides in enumerate(job_overrides)
                ]
                # every job runs to its end before a failure is raised here (joblib stops
                # at the first; either way the recording launcher launches again the jobs
                # that did not run)
                returns = [future.exception() or future.result() for future in futures]
        finally:
            _LAUNCH.clear()
            gc.unfreeze()
        for value in returns:
            if isinstance(value, BaseException):
                raise value
        return returns  # type: ignore[return-value]


def _in_worker() -> None:
    """A forked worker lets go of what only the sweep's process drives (its progress bar)."""
    from mazebot_lab.sweep.callback import leave_bars_to_parent

    leave_bars_to_parent()


def _execute(idx: int, overrides: list[str]) -> JobReturn:
    """One job in a worker, as the joblib launcher's ``execute_job`` runs it; it comes back
    without its two configs (they are in its .hydra directory)."""
    launcher = _LAUNCH[0]
    assert launcher.config is not None and launcher.hydra_context is not None
    assert launcher.task_function is not None
    setup_globals()
    config = launcher.hydra_context.config_loader.load_sweep_config(launcher.config, overrides)
    with open_dict(config):
        config.hydra.job.id = f"{config.hydra.job.name}_{idx}"
        config.hydra.job.num = idx
    HydraConfig.instance().set_config(config)
    ret = run_job(
        hydra_context=launcher.hydra_context,
        config=config,
        task_function=launcher.task_function,
        job_dir_key="hydra.sweep.dir",
        job_subdir_key="hydra.sweep.subdir",
    )
    ret.cfg = None
    ret.hydra_cfg = None
    value = ret._return_value
    if isinstance(value, BaseException):  # it must cross back: its type and text
        ret.return_value = _portable(value)
    return ret


def _portable(error: BaseException) -> BaseException:
    import pickle

    try:
        pickle.loads(pickle.dumps(error))
    except Exception:
        return RuntimeError(f"{type(error).__name__}: {error}")
    return error
