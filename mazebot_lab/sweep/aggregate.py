"""One results table per sweep: a row per job, its overrides as columns, its summary fields."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from mazebot_lab.errors import BadInputError

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"
SWEEP_CONFIG = "multirun.yaml"  # Hydra writes it into every sweep directory when it starts
# libyaml's parser with PyYAML's safe constructor: the same values, read several times faster
# (a sweep of 10,000 jobs reads 10,000 overrides files and their values).
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _safe_load(text: str) -> Any:
    return yaml.load(text, Loader=_LOADER)


def check_sweep_dir(sweep_dir: Path) -> None:
    """Refuse what is no sweep directory (a run directory, outputs/, any other folder)."""
    if not sweep_dir.is_dir():
        raise BadInputError(f"sweep directory not found: '{sweep_dir}'")
    if not (sweep_dir / SWEEP_CONFIG).is_file():
        what = "a run directory" if (sweep_dir / ".hydra").is_dir() else "no sweep directory"
        raise BadInputError(f"'{sweep_dir}' is {what}: it has no {SWEEP_CONFIG}")


def job_dirs(sweep_dir: Path) -> list[Path]:
    """Every job directory of a sweep: those Hydra gave an ``.hydra/overrides.yaml``."""
    return sorted(p.parent.parent for p in sweep_dir.glob("*/.hydra/overrides.yaml"))


def read_overrides(job_dir: Path) -> dict[str, Any]:
    """The job's command-line overrides as {key: value}; group choices keep their option name."""
    raw = _safe_load((job_dir / ".hydra" / "overrides.yaml").read_text()) or []
    out: dict[str, Any] = {}
    for item in raw:
        key, _, value = str(item).partition("=")
        key = key.lstrip("+~")
        if key.startswith("hydra"):
            continue
        out[key] = _value(value)
    return out


def _value(text: str) -> Any:
    """An override's value as Hydra reads it: YAML, but only true/false are booleans
    (YAML 1.1 would turn sensors.reflectance.mode=on into True)."""
    try:
        parsed = _safe_load(text)
    except yaml.YAMLError:
        return text
    if isinstance(parsed, bool) and text.strip().lower() not in ("true", "false"):
        return text
    return parsed


def job_row(job_dir: Path) -> dict[str, Any]:
    row: dict[str, Any] = {"job": job_dir.name}
    row.update(read_overrides(job_dir))
    summary_path = job_dir / "summary.json"
    if summary_path.exists():
        try:
            summary = json.loads(summary_path.read_text())
        except json.JSONDecodeError as exc:
            summary = {"outcome": "error", "error": f"unreadable summary.json: {exc}"}
    else:  # the job died before it could record anything
        summary = {"outcome": "error", "error": "no summary.json (the job did not finish)"}
    for key, value in summary.items():
        if key in row and key != "job":
            key = f"summary.{key}"
        row[key] = value
    return row


def aggregate(sweep_dir: Path) -> pd.DataFrame:
    """Build the table and write results.csv and results.parquet into the sweep directory."""
    check_sweep_dir(sweep_dir)
    jobs = job_dirs(sweep_dir)
    if not jobs:
        raise BadInputError(f"'{sweep_dir}' holds no sweep jobs (no */.hydra/overrides.yaml)")
    table = pd.DataFrame([job_row(j) for j in jobs])
    for column in table.columns:
        # A column that mixes words with numbers (seed=1,abc) is written as text.
        kinds = {type(v) for v in table[column] if v is not None and v == v}
        if str in kinds and len(kinds) > 1:
            table[column] = table[column].map(lambda v: v if v is None or v != v else str(v))
    for column in table.columns:  # lists and dicts as JSON text: csv and parquet agree
        if table[column].map(lambda v: isinstance(v, (list, dict))).any():
            table[column] = table[column].map(
                lambda v: json.dumps(v) if isinstance(v, (list, dict)) else v
            )
    table.to_csv(sweep_dir / RESULTS_CSV, index=False)
    table.to_parquet(sweep_dir / RESULTS_PARQUET, index=False)
    return table
