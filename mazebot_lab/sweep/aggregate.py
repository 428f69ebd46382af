"""One results table per sweep: a row per job, its overrides as columns, its summary fields."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from mazebot_lab.errors import BadInputError

if TYPE_CHECKING:  # pandas is imported where it is used: a sweep job never needs it
    import pandas as pd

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


BATCH_JOBS = 1000  # rows held at a time: the memory does not grow with the job count


@dataclass(frozen=True)
class Results:
    """What ``write_results`` wrote: the job count and how many jobs had each outcome."""

    jobs: int
    outcomes: dict[str, int]


def _plain_row(job_dir: Path) -> dict[str, Any]:
    """``job_row`` with lists and dicts as JSON text (csv and parquet agree on them)."""
    return {
        k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in job_row(job_dir).items()
    }


def _column_types(kinds: dict[str, set[type]], nulls: dict[str, bool]) -> dict[str, str]:
    """Each column's type over the whole sweep, as pandas would infer it from every row at
    once: a column that mixes words with numbers (seed=1,abc) is text; whole numbers with a
    gap are floats; booleans with a gap stay booleans (nullable)."""
    out = {}
    for column, found in kinds.items():
        if not found:
            out[column] = "null"
        elif str in found:
            out[column] = "str"
        elif found == {bool}:
            out[column] = "bool"
        elif found <= {int} and not nulls[column]:
            out[column] = "int"
        elif found <= {int, float}:
            out[column] = "float"
        else:  # booleans with numbers
            out[column] = "object"
    return out


def _arrow_schema(types: dict[str, str]) -> Any:
    import pyarrow as pa  # type: ignore[import-untyped]

    arrow = {
        "null": pa.null(),
        "str": pa.string(),
        "bool": pa.bool_(),
        "int": pa.int64(),
        "float": pa.float64(),
        "object": pa.string(),
    }
    return pa.schema([(column, arrow[t]) for column, t in types.items()])


def _batch_frame(rows: list[dict[str, Any]], types: dict[str, str]) -> pd.DataFrame:
    import pandas as pd

    table = pd.DataFrame(rows, columns=list(types))
    for column, t in types.items():
        values = table[column]
        if t in ("str", "object"):
            table[column] = values.map(lambda v: v if v is None or v != v else str(v)).astype(
                object
            )
        elif t == "float":
            table[column] = values.astype("float64")
        elif t == "int":
            table[column] = values.astype("int64")
        elif t == "bool":
            table[column] = values.astype("boolean")
        elif t == "null":  # None throughout: pandas makes NaN of it where a row has no such key
            table[column] = pd.Series([None] * len(table), dtype=object)
    return table


def write_results(sweep_dir: Path) -> Results:
    """Write results.csv and results.parquet into the sweep directory, a batch of jobs at a
    time (two passes over the jobs: the columns and their types, then the rows)."""
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    check_sweep_dir(sweep_dir)
    jobs = job_dirs(sweep_dir)
    if not jobs:
        raise BadInputError(f"'{sweep_dir}' holds no sweep jobs (no */.hydra/overrides.yaml)")
    kinds: dict[str, set[type]] = {}
    nulls: dict[str, bool] = {}
    outcomes: dict[str, int] = {}
    for i, job in enumerate(jobs):
        row = _plain_row(job)
        for column in kinds.keys() - row.keys():
            nulls[column] = True
        for column, value in row.items():
            if column not in kinds:
                kinds[column], nulls[column] = set(), i > 0
            if value is None or value != value:
                nulls[column] = True
            else:
                kinds[column].add(type(value))
        outcome = row.get("outcome")
        if outcome is not None:
            outcomes[str(outcome)] = outcomes.get(str(outcome), 0) + 1
    types = _column_types(kinds, nulls)
    schema = _arrow_schema(types)
    csv_path = sweep_dir / RESULTS_CSV
    with pq.ParquetWriter(sweep_dir / RESULTS_PARQUET, schema) as parquet:
        for start in range(0, len(jobs), BATCH_JOBS):
            batch = _batch_frame([_plain_row(j) for j in jobs[start : start + BATCH_JOBS]], types)
            batch.to_csv(csv_path, index=False, header=start == 0, mode="w" if start == 0 else "a")
            parquet.write_table(_to_arrow(batch, schema))
    return Results(len(jobs), outcomes)


def _to_arrow(batch: pd.DataFrame, schema: Any) -> Any:
    import pyarrow as pa

    return pa.Table.from_pandas(batch, schema=schema, preserve_index=False)


def aggregate(sweep_dir: Path) -> pd.DataFrame:
    """Write results.csv and results.parquet (``write_results``) and return the table."""
    import pandas as pd

    write_results(sweep_dir)
    return pd.read_parquet(sweep_dir / RESULTS_PARQUET)
