"""The command line: ``python -m mazebot_lab [overrides]`` (``-m`` for a sweep).

Hydra composes the config; this module turns it into typed objects, hands them to the runner
and maps failures to exit statuses: 0 when the run was carried out (whatever its outcome), 2 for
bad input with one ``error: ...`` line on stderr, 1 for an internal fault.
"""

from __future__ import annotations

import gc
import os
import sys
import traceback
from pathlib import Path
from typing import NoReturn

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from mazebot_lab.cli_flags import check_flags
from mazebot_lab.config import mode_compose
from mazebot_lab.config.build import build_run_config, config_errors, one_line
from mazebot_lab.config.store import register
from mazebot_lab.errors import BadInputError, RunInterrupted
from mazebot_lab.interruption import signal_name
from mazebot_lab.run_dir import cannot_make, claim_run_dir
from mazebot_lab.runner import run_job
from mazebot_lab.sweep import hydra_files
from mazebot_lab.sweep.callback import ERRORED_SWEEPS

EXIT_OK, EXIT_FAULT, EXIT_BAD_INPUT = 0, 1, 2

# Every job's .hydra files through libyaml: here, because a joblib worker imports the task's
# module before its first job.
hydra_files.install()

# The single run's failure, raised again by main() once Hydra has returned (a task function
# that raises makes Hydra print its own report first).
_failure: list[BaseException] = []
# Set once Hydra calls the task: an OSError before that is Hydra failing to make a directory.
_started: list[bool] = []


@hydra.main(config_path="pkg://mazebot_lab.conf", config_name="config", version_base="1.3")
def _task(cfg: DictConfig) -> None:
    _started.append(True)
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    base_dir = Path(hydra.utils.get_original_cwd())
    # A sweep job never raises: it records its outcome and error, and the sweep goes on.
    in_sweep = hc.mode == RunMode.MULTIRUN
    try:
        # a sweep's jobs: the sweeper refused a sweep directory holding runs already
        claim_run_dir(run_dir, overwrite=in_sweep or cfg.get("overwrite") is True)
        run_job(lambda: build_run_config(cfg), run_dir, base_dir, in_sweep=in_sweep)
    except Exception as exc:
        _failure.append(exc)


def main() -> None:
    """Entry point of ``python -m mazebot_lab`` and the ``mazebot-lab`` script."""
    try:
        _main()
    finally:
        # The command is done, its files closed. What the process holds is left to the OS:
        # frozen, the interpreter's exit does not collect it again (0.2 s at the end of
        # every command, as long as a lab3 run). Exit handlers and finalizers still run.
        gc.freeze()


def _main() -> None:
    # Hydra re-raises instead of printing its own multi-line report; we report below.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    register()
    mode_compose.install()  # the primary config composed once, not twice, before the task
    try:
        check_flags(sys.argv[1:])
        _task()
        if _failure:
            raise _failure.pop()
        if ERRORED_SWEEPS:
            _fail(EXIT_FAULT, f"error: {ERRORED_SWEEPS[-1]}")
    except BadInputError as exc:
        _fail(EXIT_BAD_INPUT, f"error: {one_line(exc)}")
    except config_errors() as exc:
        _fail(EXIT_BAD_INPUT, f"error: {one_line(exc)}")
    except OSError as exc:
        if _started or exc.filename is None:
            _internal(exc)
        _fail(EXIT_BAD_INPUT, f"error: {cannot_make(str(exc.filename), exc)}")
    except (ValueError, TypeError) as exc:  # before the task: Hydra refusing an override
        if _started:
            _internal(exc)
        _fail(EXIT_BAD_INPUT, f"error: {one_line(exc)}")
    except RunInterrupted as stop:
        _fail(128 + stop.signum, f"interrupted by {signal_name(stop.signum)}")
    except KeyboardInterrupt:
        _fail(130, "interrupted")
    except Exception as exc:
        _internal(exc)


def _internal(exc: BaseException) -> NoReturn:
    """An internal fault: said in one line, the details reachable."""
    if os.environ.get("MAZEBOT_DEBUG"):
        traceback.print_exc()
    _fail(
        EXIT_FAULT,
        f"internal error: {type(exc).__name__}: {one_line(exc)} "
        "(set MAZEBOT_DEBUG=1 for the traceback)",
    )


def _fail(status: int, message: str) -> NoReturn:
    print(message, file=sys.stderr)
    sys.exit(status)
