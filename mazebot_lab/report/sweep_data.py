"""A sweep as the analyses see it: its results table, and its jobs' run directories."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pandas as pd

from mazebot_lab.errors import BadInputError
from mazebot_lab.sweep.aggregate import RESULTS_CSV, RESULTS_PARQUET, aggregate


def load_results(sweep_dir: Path) -> pd.DataFrame:
    """The sweep's results table (results.parquet, else results.csv, else built now)."""
    if not sweep_dir.is_dir():
        raise BadInputError(f"sweep directory not found: '{sweep_dir}'")
    if (sweep_dir / RESULTS_PARQUET).exists():
        table = pd.read_parquet(sweep_dir / RESULTS_PARQUET)
    elif (sweep_dir / RESULTS_CSV).exists():
        table = pd.read_csv(sweep_dir / RESULTS_CSV)
    else:
        table = aggregate(sweep_dir)
    for column in table.columns:
        if pd.api.types.is_string_dtype(table[column]) or table[column].dtype == object:
            table[column] = table[column].map(unescape_override)
    return table


# Hydra escapes these in the overrides it hands each sweep job (``a.py\\:plan``).
_HYDRA_ESCAPE = re.compile(r"\\([\\()\[\]{}:=, \t])")


def unescape_override(value: Any) -> Any:
    """A value as the user typed it: ``students/ana.py:plan``, not ``students/ana.py\\:plan``."""
    return _HYDRA_ESCAPE.sub(r"\1", value) if isinstance(value, str) else value


def json_field(value: Any) -> Any:
    """A list or dict column value as stored in the table (JSON text), decoded."""
    if isinstance(value, str) and value[:1] in "[{":
        try:
            return json.loads(value)
        except ValueError:
            return value
    return value


def job_dir(sweep_dir: Path, row: pd.Series) -> Path:
    return sweep_dir / str(row["job"])
