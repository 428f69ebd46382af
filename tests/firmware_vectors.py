"""The firmware's golden vectors (tests/data/golden/) and a skip when no C compiler is here."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from mazebot_lab.firmware.build import FirmwareBuildError, compiler

GOLDEN = Path(__file__).resolve().parent / "data" / "golden"


def needs_compiler() -> None:
    """Skip (with the reason) where the control core cannot be built for the host."""
    try:
        compiler()
    except FirmwareBuildError as e:
        pytest.skip(str(e))


def control_scenarios() -> list[dict[str, Any]]:
    scenarios: list[dict[str, Any]] = json.loads((GOLDEN / "control_steps.json").read_text())
    return scenarios


def link_cases() -> list[dict[str, Any]]:
    cases: list[dict[str, Any]] = json.loads((GOLDEN / "link_frames.json").read_text())
    return cases
