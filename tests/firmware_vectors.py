"""The firmware's golden vectors (tests/data/golden/) and a skip when no C compiler is here."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from mazebot_lab.firmware.build import FirmwareBuildError, compiler
from mazebot_lab.robot.params import ControllerParams

GOLDEN = Path(__file__).resolve().parent / "data" / "golden"


def needs_compiler() -> None:
    """Skip (with the reason) where the control core cannot be built for the host."""
    try:
        compiler()
    except FirmwareBuildError as e:
        pytest.skip(str(e))


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


def control_scenarios() -> list[dict[str, Any]]:
    scenarios: list[dict[str, Any]] = json.loads((GOLDEN / "control_steps.json").read_text())
    return scenarios


def scenario_params(scenario: dict[str, Any]) -> ControllerParams:
    return ControllerParams(**{k: _tuples(v) for k, v in scenario["params"].items()})


def link_cases() -> list[dict[str, Any]]:
    cases: list[dict[str, Any]] = json.loads((GOLDEN / "link_frames.json").read_text())
    return cases
