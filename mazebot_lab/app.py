"""The command line: ``python -m mazebot_lab [overrides]`` (``-m`` for a sweep).

Hydra composes the config; this module turns it into typed objects, hands them to the runner
and maps failures to exit statuses: 0 when the run was carried out (whatever its outcome), 2 for
bad input with one ``error: ...`` line on stderr, 1 for an internal fault.
"""

from __future__ import annotations

import os
import sys
import traceback
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from mazebot_lab.cli_flags import check_flags
from mazebot_lab.config.build import build_run_config, config_errors, one_line
from mazebot_lab.config.store import register
from mazebot_lab.errors import BadInputError
from mazebot_lab.runner import run_job

EXIT_OK, EXIT_FAULT, EXIT_BAD_INPUT = 0, 1, 2

# The single run's failure, raised again by main() once Hydra has returned (a task function
# that raises makes Hydra print its own report first).
_failure: list[BaseException] = []


@hydra.main(config_path="pkg://mazebot_lab.conf", config_name="config", version_base="1.3")
def _task(cfg: DictConfig) -> None:
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    base_dir = Path(hydra.utils.get_original_cwd())
    # A sweep job never raises: it records its outcome and error, and the sweep goes on.
    in_sweep = hc.mode == RunMode.MULTIRUN
    try:
        run_job(lambda: build_run_config(cfg), run_dir, base_dir, in_sweep=in_sweep)
    except Exception as exc:
        _failure.append(exc)


def main() -> None:
    """Entry point of ``python -m mazebot_lab`` and the ``mazebot-lab`` script."""
    # Hydra re-raises instead of printing its own multi-line report; we report below.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    register()
    try:
        check_flags(sys.argv[1:])
        _task()
        if _failure:
            raise _failure.pop()
    except BadInputError as exc:
        _fail(EXIT_BAD_INPUT, f"error: {one_line(exc)}")
    except config_errors() as exc:
        _fail(EXIT_BAD_INPUT, f"error: {one_line(exc)}")
    except KeyboardInterrupt:
        _fail(130, "interrupted")
    except Exception as exc:  # an internal fault: say so in one line, keep the details reachable
        if os.environ.get("MAZEBOT_DEBUG"):
            traceback.print_exc()
        _fail(
            EXIT_FAULT,
            f"internal error: {type(exc).__name__}: {one_line(exc)} "
            "(set MAZEBOT_DEBUG=1 for the traceback)",
        )


def _fail(status: int, message: str) -> None:
    print(message, file=sys.stderr)
    sys.exit(status)
