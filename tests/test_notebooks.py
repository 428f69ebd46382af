"""The notebooks run on small real runs and sweeps and become HTML pages with their figures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import jupytext  # type: ignore[import-untyped]
import pandas as pd
import pytest

from mazebot_lab.report.notebooks import (
    ALL_NOTEBOOKS,
    PARAMETERS_TAG,
    build_report,
    notebooks_dir,
    read_notebook,
)

ROOT = Path(__file__).resolve().parents[1]
PLANNERS = ROOT / "tests" / "data" / "planners"
EMBEDDED_PNG = "data:image/png;base64,"


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    proc = subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    return proc


def small_sweep(tmp: Path, name: str, *overrides: str) -> Path:
    sweep_dir = tmp / name
    cli("-m", "mazebot_lab", "-m", *overrides, f"hydra.sweep.dir={sweep_dir}")
    return sweep_dir


def test_every_notebook_is_a_percent_script_with_a_parameters_cell(tmp_path: Path) -> None:
    found = [p.stem for p in notebooks_dir().glob("*.py") if p.name != "__init__.py"]
    assert sorted(found) == sorted(ALL_NOTEBOOKS)
    for name in ALL_NOTEBOOKS:
        nb = jupytext.read(notebooks_dir() / f"{name}.py")
        tags = [c.metadata.get("tags", []) for c in nb.cells]
        assert sum(PARAMETERS_TAG in t for t in tags) == 1, name
        injected = read_notebook(name, tmp_path)
        at = next(i for i, t in enumerate(tags) if PARAMETERS_TAG in t)
        assert injected.cells[at + 1].source == f"input_dir = {str(tmp_path.resolve())!r}"


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A run and three tiny sweeps (4 jobs each, a few seconds of simulated time)."""
    tmp = tmp_path_factory.mktemp("runs")
    short = "backend.max_sim_time_s=4"
    run_dir = tmp / "run"
    cli("-m", "mazebot_lab", "maze=lab1", short, f"hydra.run.dir={run_dir}")
    return {
        "run": run_dir,
        "lighting": small_sweep(
            tmp,
            "lighting",
            "+experiment=lighting_study",
            "lighting=standard,sunlight",
            "seed=0",
            short,
        ),
        "localization": small_sweep(
            tmp,
            "localization",
            "+experiment=localization_study",
            "seed=0",
            "landmarks.clutter.sources_per_cell=0,2",
            "landmarks.clutter.moment_Am2=0.2",
            short,
        ),
        "grading": small_sweep(
            tmp,
            "grading",
            "+experiment=planner_grading",
            "maze=lab1,lab2",
            f"planner.entry={PLANNERS / 'good.py'}:plan,{PLANNERS / 'through_wall.py'}:plan",
            short,
        ),
    }


def pngs(page: Path) -> int:
    return page.read_text().count(EMBEDDED_PNG)


@pytest.mark.slow
def test_run_report_from_the_command_line(runs: dict[str, Path], tmp_path: Path) -> None:
    out = cli("-m", "mazebot_lab.report", str(runs["run"]), "--out", str(tmp_path)).stdout
    assert out.strip() == f"run_report: {tmp_path / 'run_report.html'}"
    page = tmp_path / "run_report.html"
    assert pngs(page) >= 3  # trajectory, sensor traces, operations and borders
    assert "true crossings" in page.read_text()


@pytest.mark.slow
def test_lighting_study_report(runs: dict[str, Path]) -> None:
    sweep, page = build_report(runs["lighting"])
    assert (sweep.name, page.name) == ("sweep_report", "lighting_study")
    html = page.html.read_text()
    assert pngs(page.html) >= 1 and "sunlight" in html and "ci_high" in html
    # any sweep gets the sweep report: the swept key, its rates, times, the runs
    html = sweep.html.read_text()
    assert 'id="lighting"' in html and 'id="sensors.reflectance.mode"' in html
    assert pngs(sweep.html) >= 2  # the grid of the two keys, the times
    assert html.count("trajectory</a>") == 4  # one link per job
    assert "input_dir" not in html  # no code cells on the page


@pytest.mark.slow
def test_sensor_calibration_report(runs: dict[str, Path], tmp_path: Path) -> None:
    [page] = build_report(runs["lighting"], tmp_path, ["sensor_calibration"])
    html = page.html.read_text()
    assert "tdL paper" in html and "151-2000" in html


@pytest.mark.slow
def test_localization_study_report(runs: dict[str, Path]) -> None:
    [page] = build_report(runs["localization"], names=["localization_study"])
    html = page.html.read_text()
    assert page.name == "localization_study" and "missed_share" in html
    assert pngs(page.html) >= 1


@pytest.mark.slow
def test_planner_grading_report_writes_a_sheet_to_hand_back(runs: dict[str, Path]) -> None:
    [page] = build_report(runs["grading"], names=["planner_grading"])
    assert page.name == "planner_grading"
    sheet = pd.read_csv(page.html.parent / "grades.csv").set_index("student")
    good = next(s for s in sheet.index if "good.py" in s)
    wall = next(s for s in sheet.index if "through_wall.py" in s)
    assert sheet.loc[good, "valid"] == 2 and sheet.loc[good, "optimal"] == 2
    assert sheet.loc[wall, "valid"] == 0
    assert (page.html.parent / "grades.html").exists()
