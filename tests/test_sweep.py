"""A sweep leaves one results table; a failing job is a row, not the end of the sweep."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pandas as pd
import pytest
from subprocesses import python_m

from mazebot_lab.config.store import path_safe


def sweep(sweep_dir: Path, *overrides: str) -> subprocess.CompletedProcess[str]:
    return python_m("mazebot_lab", "-m", f"hydra.sweep.dir={sweep_dir}", *overrides, timeout=300)


def test_a_dry_run_sweep_leaves_one_table_with_overrides_and_summary_fields(
    tmp_path: Path,
) -> None:
    proc = sweep(
        tmp_path, "maze=lab1,file", "maze.path=null,tests/nothing.txt", "dry_run=true", "seed=3"
    )
    # jobs that could not run make the sweep fail, saying how many and where the table is
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == (
        f"error: 3 of 4 sweep jobs could not run (outcome error); their errors are in "
        f"{tmp_path / 'results.csv'}"
    )
    table = pd.read_csv(tmp_path / "results.csv")
    assert len(table) == 4
    parquet = pd.read_parquet(tmp_path / "results.parquet")
    assert list(parquet["job"]) == list(table["job"])
    assert list(parquet["outcome"]) == list(table["outcome"])
    assert {"maze", "maze.path", "seed", "outcome", "planned_cells", "error"} <= set(table.columns)
    assert set(table["seed"]) == {3}
    planned = table[table["outcome"] == "planned"]
    assert list(planned["maze"]) == ["lab1"]
    errors = table[table["outcome"] == "error"]
    assert len(errors) == 3  # lab1 with a path too, file with no path, a missing file
    assert errors["error"].str.contains("got both|got neither|not found").all()
    # every job had a directory of its own
    assert table["job"].nunique() == 4


def test_aggregate_rebuilds_the_table_alone(tmp_path: Path) -> None:
    assert sweep(tmp_path, "maze=lab1,lab2", "dry_run=true").returncode == 0
    (tmp_path / "results.csv").unlink()
    (tmp_path / "results.parquet").unlink()
    proc = python_m("mazebot_lab.aggregate", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(table["maze"]) == ["lab1", "lab2"]
    assert set(table["outcome"]) == {"planned"}


def test_aggregate_of_a_directory_that_is_no_sweep(tmp_path: Path) -> None:
    proc = python_m("mazebot_lab.aggregate", str(tmp_path / "none"))
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ") and "none" in proc.stderr


def test_job_directory_names_have_no_separators() -> None:
    assert path_safe("maze=file,maze.path=../shared/mazes/a b.txt") == (
        "maze=file,maze.path=__shared_mazes_a_b.txt"
    )
    assert "/" not in path_safe("x=/" * 100) and len(path_safe("x" * 500)) == 120


def test_override_values_keep_words_that_yaml_1_1_reads_as_booleans() -> None:
    from mazebot_lab.sweep.aggregate import _value

    assert _value("on") == "on" and _value("off") == "off" and _value("yes") == "yes"
    assert _value("true") is True and _value("False") is False
    assert _value("3") == 3 and _value("[1,2]") == [1, 2] and _value("lab3") == "lab3"


@pytest.mark.parametrize("launcher", ["basic", "joblib"])
def test_a_job_whose_config_does_not_compose_is_a_row_and_the_sweep_goes_on(
    tmp_path: Path, launcher: str
) -> None:
    proc = sweep(
        tmp_path, "maze=lab1", "seed=1,abc,2", "dry_run=true", f"hydra/launcher={launcher}"
    )
    assert proc.returncode == 1, proc.stderr
    assert "1 of 3 sweep jobs could not run" in proc.stderr
    table = pd.read_parquet(tmp_path / "results.parquet").set_index("seed")
    assert list(table.index) == ["1", "abc", "2"]
    assert list(table["outcome"]) == ["planned", "error", "planned"]
    assert "abc" in table.loc["abc", "error"] and "Integer" in table.loc["abc", "error"]
    # each good job ran once: one result line each, and each progress count printed once
    assert proc.stdout.count("lab1: planned") == 2, proc.stdout
    progress = [line for line in proc.stdout.splitlines() if line.startswith("[")]
    assert len(progress) == len(set(progress)), progress


def test_a_sweep_directory_holding_runs_is_refused_unless_overwritten(tmp_path: Path) -> None:
    assert sweep(tmp_path, "maze=lab1,lab2", "dry_run=true").returncode == 0
    again = sweep(tmp_path, "maze=lab3", "dry_run=true")
    assert again.returncode == 2
    assert (
        again.stderr.strip()
        .splitlines()[-1]
        .startswith(f"error: sweep directory '{tmp_path}' already holds runs")
    )
    assert sweep(tmp_path, "maze=lab3", "dry_run=true", "overwrite=true").returncode == 0
    table = pd.read_csv(tmp_path / "results.csv")
    assert list(table["maze"]) == ["lab3"]  # the old sweep's jobs are gone


@pytest.mark.parametrize("command", ["mazebot_lab.aggregate", "mazebot_lab.sweep.progress"])
def test_aggregate_and_progress_refuse_a_folder_that_is_no_sweep(
    tmp_path: Path, command: str
) -> None:
    # a folder of run directories (outputs/DATE) looks like a sweep's job directories
    for name in ("run_a", "run_b"):
        (tmp_path / name / ".hydra").mkdir(parents=True)
        (tmp_path / name / ".hydra" / "overrides.yaml").write_text("- seed=1\n")
        (tmp_path / name / "summary.json").write_text('{"outcome": "planned"}')
    proc = python_m(command, str(tmp_path))
    assert proc.returncode == 2
    assert proc.stderr == f"error: '{tmp_path}' is no sweep directory: it has no multirun.yaml\n"
    assert not (tmp_path / "results.csv").exists()
    run = python_m(command, str(tmp_path / "run_a"))
    assert run.returncode == 2 and "is a run directory" in run.stderr


def test_a_column_null_in_some_jobs_and_missing_in_others_is_a_null_column(
    tmp_path: Path,
) -> None:
    from mazebot_lab.sweep.aggregate import write_results

    (tmp_path / "multirun.yaml").write_text("{}\n")
    for n, summary in enumerate(['{"outcome": "lost", "reason": null}', '{"outcome": "lost"}']):
        (tmp_path / str(n) / ".hydra").mkdir(parents=True)
        (tmp_path / str(n) / ".hydra" / "overrides.yaml").write_text(f"- seed={n}\n")
        (tmp_path / str(n) / "summary.json").write_text(summary)
    assert write_results(tmp_path).jobs == 2
    table = pd.read_parquet(tmp_path / "results.parquet")
    assert table["reason"].isna().all() and list(table["seed"]) == [0, 1]
    assert (tmp_path / "results.csv").read_text().splitlines() == [
        "job,seed,outcome,reason",
        "0,0,lost,",
        "1,1,lost,",
    ]
