"""A progress bar of a run's simulated time, on a terminal only.

It appears (on stderr) once a run has taken two wall seconds, and never when stderr is not
a terminal (a test, a pipe, a sweep job's log). While it is shown, the console's log lines
are written above it instead of through it.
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
            disable=None,  # None: only on a terminal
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
