"""Localization across a sweep: per run, true crossings against detected borders (false
and missed detections), summed by strategy and clutter."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.report.crossings import DEFAULT_TOLERANCE_S, run_detections
from mazebot_lab.report.run_data import load_run
from mazebot_lab.report.stats import wilson_interval

STRATEGY = "localization"
CLUTTER = ("landmarks.clutter.sources_per_cell", "landmarks.clutter.moment_Am2")


def detections_per_job(
    sweep_dir: Path, table: pd.DataFrame, tolerance_s: float = DEFAULT_TOLERANCE_S
) -> pd.DataFrame:
    """The table's rows with ``crossings``, ``detections``, ``false``, ``missed`` added;
    jobs without a readable log are left out."""
    rows = []
    for _, job in table.iterrows():
        try:
            run = load_run(sweep_dir / str(job["job"]))
        except (BadInputError, LogError):
            continue
        crossings, match = run_detections(run.topics, run.sensor_x_m(), tolerance_s)
        rows.append(
            {
                **job.to_dict(),
                "crossings": len(crossings),
                "detections": len(match.pairs) + len(match.false_s),
                "false": len(match.false_s),
                "missed": len(match.missed_s),
            }
        )
    return pd.DataFrame(rows)


def detection_summary(per_job: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """Per group: runs, crossings, false detections per 100 crossings, and the missed share
    of crossings with its Wilson interval."""
    rows = []
    for key, group in per_job.groupby(list(by), sort=True, dropna=False):
        values = key if isinstance(key, tuple) else (key,)
        crossings = int(group["crossings"].sum())
        missed = int(group["missed"].sum())
        false = int(group["false"].sum())
        low, high = wilson_interval(missed, crossings)
        rows.append(
            {
                **dict(zip(by, values, strict=True)),
                "runs": len(group),
                "crossings": crossings,
                "false": false,
                "false_per_100_crossings": 100 * false / crossings if crossings else float("nan"),
                "missed": missed,
                "missed_share": missed / crossings if crossings else float("nan"),
                "missed_ci_low": low,
                "missed_ci_high": high,
            }
        )
    return pd.DataFrame(rows)
