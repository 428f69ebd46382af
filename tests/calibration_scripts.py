"""The calibration scripts (calibration/*.py), loaded as modules for the tests that run them."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

CALIBRATION = Path(__file__).resolve().parents[1] / "calibration"


def load(name: str) -> ModuleType:
    if str(CALIBRATION) not in sys.path:
        sys.path.insert(0, str(CALIBRATION))  # border.py imports table3 as a sibling
    spec = importlib.util.spec_from_file_location(name, CALIBRATION / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
