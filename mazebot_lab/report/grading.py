"""Grading students' planners over a set of mazes: validity, optimality, execution success."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mazebot_lab.report.sweep_data import json_field

NOT_VALID = ("invalid_plan", "error")  # no usable plan: rejected output, or a routine that failed
NOT_DRIVEN = ("planned", "invalid_plan", "error")


def student_column(table: pd.DataFrame) -> str:
    """The column naming each job's planner: ``planner.entry`` when swept, else ``planner``."""
    for column in ("planner.entry", "planner"):
        if column in table:
            return column
    raise KeyError("the results table has neither a planner.entry nor a planner column")


def grade_jobs(table: pd.DataFrame) -> pd.DataFrame:
    """One row per job: student, maze, valid, planned and shortest steps, optimal,
    extra steps, driven outcome, reached, and why a plan was not valid."""
    student = student_column(table)
    rows = []
    for _, job in table.iterrows():
        outcome = str(job["outcome"])
        valid = outcome not in NOT_VALID
        cells = json_field(job.get("planned_cells"))
        planned = len(cells) - 1 if valid and isinstance(cells, list) and cells else None
        shortest = job.get("shortest_path_cells")
        shortest = None if shortest is None or pd.isna(shortest) else int(shortest)
        reason = next(
            (str(job[c]) for c in ("reason", "error") if c in job and isinstance(job[c], str)), ""
        )
        rows.append(
            {
                "student": job[student],
                "maze": job.get("maze"),
                "valid": valid,
                "planned_steps": planned,
                "shortest_steps": shortest,
                "optimal": bool(
                    planned is not None and shortest is not None and planned == shortest
                ),
                "extra_steps": None if planned is None or shortest is None else planned - shortest,
                "outcome": outcome,
                "reached": None if outcome in NOT_DRIVEN else bool(job.get("reached_target")),
                "why_not_valid": "" if valid else reason,
            }
        )
    return pd.DataFrame(rows).sort_values(["student", "maze"], kind="stable", ignore_index=True)


def grade_sheet(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per student, what a teacher hands back: mazes, valid, optimal, reached (counts), the
    mean extra steps over valid plans, and the mazes whose plans were not valid."""
    rows = []
    for student, group in jobs.groupby("student", sort=True):
        driven = group["reached"].dropna()
        extra = pd.to_numeric(group["extra_steps"], errors="coerce").dropna()
        rows.append(
            {
                "student": student,
                "mazes": len(group),
                "valid": int(group["valid"].sum()),
                "optimal": int(group["optimal"].sum()),
                "reached": int(driven.astype(bool).sum()) if len(driven) else None,
                "driven": len(driven),
                "mean_extra_steps": float(extra.mean()) if len(extra) else np.nan,
                "not_valid_on": ", ".join(str(m) for m in group.loc[~group["valid"], "maze"]),
            }
        )
    return pd.DataFrame(rows)


def write_grades(jobs: pd.DataFrame, sheet: pd.DataFrame, out_dir: Path) -> list[Path]:
    """grades.csv / grades.html (per student) and grades_by_maze.csv (per job) into out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "grades.csv", out_dir / "grades.html", out_dir / "grades_by_maze.csv"]
    sheet.to_csv(paths[0], index=False)
    paths[1].write_text(
        "<h2>Planner grades</h2>\n"
        + sheet.to_html(index=False, na_rep="-", float_format="{:.2f}".format)
        + "\n<h2>By maze</h2>\n"
        + jobs.to_html(index=False, na_rep="-")
    )
    jobs.to_csv(paths[2], index=False)
    return paths
