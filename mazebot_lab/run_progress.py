"""A progress bar of a run's simulated time, on a terminal only.

It appears (on stderr) once a run has taken two wall seconds, and never when stderr is not
a terminal (a test, a pipe, a sweep job's log), in a sweep's jobs (the sweep's own bar counts
them: mazebot_lab.sweep.bar) or when logging is configured off (``hydra/job_logging=disabled``:
the progress logger says nothing). While it is shown, the console's log lines are written
above it instead of through it.
"""

from __future__ import annotations

import logging
from contextlib import ExitStack

from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

SHOW_AFTER_S = 2.0  # wall seconds: short runs print no bar at all
PROGRESS_LOGGER = "mazebot_lab.progress"  # its lines go to stderr (conf/hydra/job_logging)


class RunProgress:
    def __init__(self, max_sim_time_s: float) -> None:
        self._bar = tqdm(
            total=max_sim_time_s,
            unit="s",
            desc="sim time",
            delay=SHOW_AFTER_S,
            disable=None if bar_wanted() else True,  # None: only on a terminal
            leave=False,
            bar_format="{desc}: {n:.0f}/{total:.0f} s |{bar}| {elapsed} wall",
        )
        self._stack = ExitStack()
        if not self._bar.disable:
            loggers = [logging.root, logging.getLogger(PROGRESS_LOGGER)]
            self._stack.enter_context(logging_redirect_tqdm(loggers=loggers))

    def advance(self, t_s: float) -> None:
        """The run has reached sim time ``t_s``."""
        step = t_s - self._bar.n
        if step > 0:
            self._bar.update(step)

    def close(self) -> None:
        self._bar.close()
        self._stack.close()


def bar_wanted() -> bool:
    """Whether a run may show its bar: its progress logger speaks, and it is not a sweep's job."""
    if not logging.getLogger(PROGRESS_LOGGER).isEnabledFor(logging.INFO):
        return False
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    return not (HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN)
