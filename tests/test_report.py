"""The analyses behind the report: crossings, detections, Table 3, rates, grades."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from composed import compose_run
from hypothesis import given
from hypothesis import strategies as st
from subprocesses import python_m

from mazebot_lab.geometry import CELL_M
from mazebot_lab.report.crossings import match_detections, true_crossings
from mazebot_lab.report.grading import grade_jobs, grade_sheet, write_grades
from mazebot_lab.report.notebooks import notebooks_for
from mazebot_lab.report.stats import outcome_shares, rate_table, wilson_interval
from mazebot_lab.report.sweep_data import load_results, unescape_override
from mazebot_lab.report.sweep_summary import (
    by_key,
    headline,
    load_overview,
    rate_grid,
    rate_grid_figure,
    runs_table_html,
    times_figure,
)
from mazebot_lab.report.table3 import rebuild_table3


def pose_north(y_m: list[float], x_m: float = 0.5 * CELL_M) -> pd.DataFrame:
    return pd.DataFrame(
        {"x_m": x_m, "y_m": y_m, "theta_rad": math.pi / 2},
        index=pd.Index(np.arange(len(y_m)) * 0.05, name="t_s"),
    )


def test_a_robot_driving_north_crosses_a_border_when_its_side_sensors_pass_it() -> None:
    # the body centre is 5 cm short of the border at y = 0.184 m when the sensors pass it
    crossings = true_crossings(pose_north([0.10, 0.12, 0.14, 0.16]), lead_m=0.05)
    assert len(crossings) == 1
    row = crossings.iloc[0]
    assert row["t_s"] == pytest.approx(0.10)
    assert (row["from_x"], row["from_y"], row["to_x"], row["to_y"]) == (0, 0, 0, 1)


def test_jitter_on_a_border_line_is_one_crossing() -> None:
    y = [0.17, 0.19, 0.18, 0.19, 0.20, 0.25]  # over, back, over again
    assert len(true_crossings(pose_north(y), lead_m=0.0)) == 1


def test_detections_pair_with_the_nearest_crossing_once() -> None:
    match = match_detections([1.0, 1.1, 5.0], [1.05, 3.0], tolerance_s=0.4)
    assert len(match.pairs) == 1 and match.pairs[0][1] == 1.05
    assert match.false_s == [1.1, 5.0] or match.false_s == [1.0, 5.0]
    assert match.missed_s == [3.0]


@given(
    st.lists(st.floats(0, 100), max_size=20),
    st.lists(st.floats(0, 100), max_size=20),
)
def test_every_detection_and_crossing_is_counted_once(d: list[float], c: list[float]) -> None:
    match = match_detections(d, c)
    assert len(match.pairs) + len(match.false_s) == len(d)
    assert len(match.pairs) + len(match.missed_s) == len(c)
    assert all(abs(lag) <= 0.4 for lag in match.lags_s)


def test_wilson_interval_of_the_textbook_example() -> None:
    # 8 of 10: the Wilson 95 % interval is about 0.490 to 0.943
    low, high = wilson_interval(8, 10)
    assert (round(low, 3), round(high, 3)) == (0.49, 0.943)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_success_rates_and_failure_modes_by_lighting() -> None:
    table = pd.DataFrame(
        {
            "lighting": ["standard"] * 4 + ["sunlight"] * 4,
            "outcome": ["reached_target"] * 3 + ["collision"] + ["front_stop"] * 4,
        }
    )
    table["reached_target"] = table["outcome"] == "reached_target"
    rates = rate_table(table, ["lighting"]).set_index("lighting")
    assert rates.loc["standard", "rate"] == 0.75 and rates.loc["sunlight", "rate"] == 0.0
    assert rates.loc["sunlight", "ci_low"] == 0.0 < rates.loc["sunlight", "ci_high"] < 0.5
    shares = outcome_shares(table, ["lighting"])
    assert shares.loc["sunlight", "front_stop"] == 1.0
    assert np.allclose(shares.sum(axis=1), 1.0)


def test_table3_bins_readings_beside_the_paper_intervals() -> None:
    samples = pd.DataFrame(
        {
            "tdL_us": [20.0, 30.0, 60.0],
            "tdR_us": [100.0, 120.0, 60.0],
            "pL": [1, 1, 1],
            "pR": [1, 1, 1],
            "position": ["RL", "RL", "RC"],
        }
    )
    paper = compose_run().sensors.table3  # conf/sensors/paper.yaml's Table 3
    table = rebuild_table3(samples, paper).set_index(["pL pR", "position"])
    assert len(table) == len(paper.rows) == 3 * 4
    rl = table.loc[("1 1", "RL")]
    assert rl["n"] == 2 and rl["tdL paper"] == "0-38" and rl["tdL inside"] == 1.0
    assert rl["tdR paper"] == "81-140" and rl["tdR inside"] == 1.0
    assert table.loc[("0 0", "RC"), "n"] == 0


def grading_table() -> pd.DataFrame:
    path = [[0, 0], [0, 1], [1, 1]]
    rows = [
        ("ana.py:plan", "lab1", "reached_target", path, 2, None),
        ("ana.py:plan", "lab2", "collision", [*path, [1, 2]], 2, None),  # one step too many
        ("ben.py:plan", "lab1", "invalid_plan", [], 2, "step 1 goes through a wall"),
        ("ben.py:plan", "lab2", "reached_target", path, 2, None),
    ]
    return pd.DataFrame(
        [
            {
                "planner.entry": e,
                "maze": m,
                "outcome": o,
                "reached_target": o == "reached_target",
                "planned_cells": json.dumps(p),
                "shortest_path_cells": s,
                "reason": r,
            }
            for e, m, o, p, s, r in rows
        ]
    )


def test_grades_say_valid_optimal_and_reached(tmp_path: Path) -> None:
    jobs = grade_jobs(grading_table())
    ana = jobs[jobs["student"] == "ana.py:plan"].set_index("maze")
    assert ana.loc["lab1", "optimal"] and not ana.loc["lab2", "optimal"]
    assert ana.loc["lab2", "extra_steps"] == 1
    ben = jobs[jobs["student"] == "ben.py:plan"].set_index("maze")
    assert not ben.loc["lab1", "valid"] and "wall" in ben.loc["lab1", "why_not_valid"]
    sheet = grade_sheet(jobs)
    by_student = sheet.set_index("student")
    assert by_student.loc["ana.py:plan", ["valid", "optimal", "reached"]].tolist() == [2, 1, 1]
    assert by_student.loc["ben.py:plan", ["valid", "optimal", "reached"]].tolist() == [1, 1, 1]
    assert by_student.loc["ben.py:plan", "not_valid_on"] == "lab1"
    paths = write_grades(jobs, sheet, tmp_path)
    assert pd.read_csv(paths[0])["student"].tolist() == ["ana.py:plan", "ben.py:plan"]
    assert "<table" in paths[1].read_text()


def test_the_report_picks_the_notebooks_whose_columns_are_present(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text('{"outcome": "collision"}')
    assert notebooks_for(run) == ["run_report"]
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    table = grading_table()
    table["job"] = [f"{i}_x" for i in range(len(table))]
    table.to_csv(sweep / "results.csv", index=False)
    assert notebooks_for(sweep) == ["sweep_report", "planner_grading"]
    table.drop(columns="planner.entry").assign(lighting="dark").to_csv(
        sweep / "results.csv", index=False
    )
    assert notebooks_for(sweep) == ["sweep_report", "lighting_study"]


def test_report_of_a_missing_directory_is_bad_input(tmp_path: Path) -> None:
    proc = python_m("mazebot_lab.report", str(tmp_path / "nothing"))
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ") and "nothing" in proc.stderr


def fake_sweep(root: Path, outcomes: dict[tuple[str, int, str], str]) -> Path:
    """A sweep directory as Hydra and the jobs leave it: its multirun.yaml, the jobs'
    overrides and summaries."""
    sweep = root / "sweep"
    sweep.mkdir(parents=True)
    (sweep / "multirun.yaml").write_text("hydra:\n  mode: MULTIRUN\n")
    for i, ((maze, seed, lighting), outcome) in enumerate(outcomes.items()):
        job = sweep / f"{i}_job"
        (job / ".hydra").mkdir(parents=True)
        overrides = [f"maze={maze}", f"seed={seed}", f"lighting={lighting}", "dry_run=false"]
        (job / ".hydra" / "overrides.yaml").write_text("".join(f"- {o}\n" for o in overrides))
        summary = {
            "outcome": outcome,
            "reached_target": outcome == "reached_target",
            "sim_time_s": 10.0 + i,
            "wall_time_s": 0.5,
            "maze": maze,
        }
        (job / "summary.json").write_text(json.dumps(summary))
        (job / "trajectory.png").write_bytes(b"png")
    return sweep


def test_the_sweep_report_compares_every_swept_key_and_pair(tmp_path: Path) -> None:
    outcomes = {
        ("lab1", 0, "standard"): "reached_target",
        ("lab1", 1, "standard"): "reached_target",
        ("lab1", 0, "sunlight"): "front_stop",
        ("lab1", 1, "sunlight"): "front_stop",
        ("lab2", 0, "standard"): "reached_target",
        ("lab2", 1, "standard"): "collision",
        ("lab2", 0, "sunlight"): "front_stop",
        ("lab2", 1, "sunlight"): "reached_target",
    }
    sweep = fake_sweep(tmp_path, outcomes)
    overview = load_overview(sweep)
    assert overview.swept == ["maze", "seed", "lighting"]
    assert overview.fixed == {"dry_run": False}
    assert overview.pairs == [("maze", "lighting")]  # seeds are replicates
    head = headline(overview)
    assert head["jobs"] == 8 and head["reached the target"] == 4
    assert head["success rate"] == "50% (95 % interval 22% to 78%)"
    lighting = by_key(overview, "lighting")
    assert lighting.loc["standard", "successes"] == 3 and lighting.loc["sunlight", "runs"] == 4
    assert lighting.loc["sunlight", "share front_stop"] == 0.75
    low, high = wilson_interval(3, 4)
    assert lighting.loc["standard", ["ci_low", "ci_high"]].tolist() == [low, high]
    grid = rate_grid(overview, "maze", "lighting")
    assert grid.loc["lab1", "sunlight"].startswith("0/2 (0%")
    assert grid.loc["lab2", "sunlight"].startswith("1/2 (50%")
    fig = rate_grid_figure(overview, "maze", "lighting")
    assert fig.axes[0].get_xlabel() == "lighting" and fig.axes[0].get_ylabel() == "maze"
    assert all(ax.get_xlabel() and ax.get_ylabel() for ax in times_figure(overview).axes)


def test_the_runs_table_links_each_job_to_its_pages(tmp_path: Path) -> None:
    sweep = fake_sweep(
        tmp_path, {("lab1", 0, "dark"): "reached_target", ("lab1", 1, "dark"): "timeout"}
    )
    (sweep / "1_job" / "report").mkdir()
    (sweep / "1_job" / "report" / "run_report.html").write_text("<html></html>")
    report_dir = sweep / "report"
    report_dir.mkdir()
    page = runs_table_html(load_overview(sweep), report_dir)
    assert '<a href="../0_job/trajectory.png">trajectory</a>' in page
    assert '<a href="../0_job/summary.json">summary</a>' in page
    assert '<a href="../1_job/report/run_report.html">run report</a>' in page
    assert "../1_job/trajectory.png" not in page  # the run report replaces them
    assert page.count("<tr>") == 3


def test_sweep_values_read_as_typed_not_as_hydra_escapes_them(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    pd.DataFrame(
        {"job": ["0_a"], "planner.entry": [r"students/ana.py\:plan"], "outcome": ["planned"]}
    ).to_csv(sweep / "results.csv", index=False)
    assert load_results(sweep)["planner.entry"].tolist() == ["students/ana.py:plan"]
    assert unescape_override(r"a\(1\, 2\)\=b") == "a(1, 2)=b"
    assert unescape_override(r"C:\dir") == r"C:\dir"  # not an escape Hydra writes


def _picture(
    path: Path,
    maze_name: str,
    shift_m: float,
    ended: str,
    target: tuple[int, int] = (1, 2),
    collisions: bool = True,
) -> bytes:
    from mazebot_lab.geometry import Pose
    from mazebot_lab.maze.load import load_maze
    from mazebot_lab.report.trajectory import plot_trajectory

    cfg = compose_run([f"maze={maze_name}"])
    maze = load_maze(cfg.maze, Path("."), cfg.camera)
    trajectory = [Pose(0.09 + shift_m * i, 0.09 + 0.002 * i, 0.1 * i) for i in range(60)]
    plot_trajectory(
        path, maze, [[(0, 0), (0, 1), (1, 1)], [(1, 1), (1, 2)]], trajectory, trajectory[::20],
        [(0.1, 0.2)] if collisions else [], title=maze_name, start=(0, 0), target=target,
        ended=ended,
    )  # fmt: skip
    return path.read_bytes()


def test_a_picture_on_a_kept_figure_is_the_picture_on_a_new_one(tmp_path: Path) -> None:
    """trajectory.png is drawn on a figure kept per maze: whatever was drawn on it before,
    the file is byte for byte the one a new figure gives."""
    from mazebot_lab.report import trajectory

    trajectory._KEPT.clear()
    first = _picture(tmp_path / "a.png", "lab3", 0.004, "ended: reached_target")
    assert len(trajectory._KEPT) == 1
    other = _picture(tmp_path / "b.png", "lab3", 0.006, "ended: collision (hit a post)")
    _picture(tmp_path / "c.png", "lab1", 0.004, "ended: lost")
    again = _picture(tmp_path / "d.png", "lab3", 0.004, "ended: reached_target")
    assert len(trajectory._KEPT) == 2
    assert again == first
    assert other != first
    trajectory._KEPT.clear()
    assert _picture(tmp_path / "e.png", "lab3", 0.006, "ended: collision (hit a post)") == other


def test_a_picture_drawn_over_the_maze_s_pixels_is_the_whole_figure_drawn(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each picture is drawn over the kept pixels of its maze, with the legend's pixels
    copied when its labels were drawn before: the file's pixels, dpi and Software text are
    those of the file savefig writes drawing the whole figure."""
    from PIL import Image

    from mazebot_lab.report import trajectory

    pairs: list[tuple[Path, Path]] = []
    drawn_over = trajectory._save

    def save_both(kept: trajectory._KeptFigure, path: Path) -> None:
        drawn_over(kept, path)
        whole = path.with_suffix(".whole.png")
        kept.fig.savefig(whole, dpi=trajectory.DPI)
        pairs.append((path, whole))

    monkeypatch.setattr(trajectory, "_save", save_both)
    trajectory._KEPT.clear()
    cases = [
        ("lab3", 0.004, "ended: reached_target", (1, 2), True),
        ("lab3", 0.006, "ended: collision (hit a post)", (1, 2), True),  # the same legend
        ("lab3", 0.005, "ended: timeout", (2, 2), False),  # another legend
        ("lab1", 0.004, "ended: lost", (1, 2), True),
        ("lab3", 0.003, "ended: front_stop", (2, 2), False),  # the second legend again
    ]
    for i, (maze_name, shift_m, ended, target, collisions) in enumerate(cases):
        _picture(tmp_path / f"{i}.png", maze_name, shift_m, ended, target, collisions)
    trajectory._KEPT.clear()
    assert len(pairs) == len(cases)
    for drawn, whole in pairs:
        with Image.open(drawn) as ours, Image.open(whole) as theirs:
            assert ours.format == "PNG" and (ours.mode, ours.size) == (theirs.mode, theirs.size)
            assert np.array_equal(np.asarray(ours), np.asarray(theirs)), drawn.name
            assert ours.info == theirs.info  # the dpi and the Software text
    assert len({drawn.read_bytes() for drawn, _ in pairs}) == len(cases)
