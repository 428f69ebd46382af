"""Running the project's commands (``python -m ...``) from the tests, as a user would."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def clean_env() -> dict[str, str]:
    """The environment without the switches that make errors print full tracebacks."""
    return {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "MAZEBOT_DEBUG")}


def python_m(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``python -m ARGS`` from the repository's root; output captured as text."""
    return subprocess.run(
        [sys.executable, "-m", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=clean_env(),
        timeout=timeout,
    )
