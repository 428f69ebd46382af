"""The sensitivity study: its design (OAT ends and Morris trajectories over the assumptions),
the design sweeper (every job recorded with its assumption values as columns), and the
analysis (OAT effects, Morris mu*, the reliable points) on a known response."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from subprocesses import python_m

from mazebot_lab.errors import ConfigError
from mazebot_lab.report.notebooks import build_report
from mazebot_lab.report.sensitivity import (
    SUCCESS,
    load_design,
    morris_indices,
    oat_effects,
    per_point,
    reliable_points,
)
from mazebot_lab.sweep.design import Assumption, build_design

TRACK = Assumption("robot.wheel_track_m", 0.0905, 0.085, 0.095, group="turns")
COAST = Assumption("robot.motors.coast_time_constant_s", 0.16, 0.08, 0.25, group="turns")
DEAD = Assumption("robot.motors.dead_zone_duty", 25.0, 10.0, 45.0, integer=True, group="motors")
FRONT = Assumption(
    "robot.sensors.0.y_m",
    0.03,
    0.015,
    0.04,
    tied_negated=("robot.sensors.1.y_m",),
    group="front",
)
LIGHT = Assumption("lighting.ambient_td_us", 1.0e5, 3.0e4, 1.0e6, scale="log", group="light")
ALL = [TRACK, COAST, DEAD, FRONT, LIGHT]
ENTRIES = (
    "assumptions.entries=[{key: robot.sensors.0.y_m, low: 0.015, high: 0.04,"
    " tied_negated: [robot.sensors.1.y_m]}]"
)


def changed(a: dict[str, float], b: dict[str, float]) -> list[str]:
    return [k for k in a if not np.isclose(a[k], b[k])]


def test_oat_moves_one_assumption_to_each_end_of_its_range() -> None:
    design = build_design(ALL, ["oat"], [[]], 0, 4, 0)
    nominal, *ends = design.points
    assert nominal.method == "nominal" and len(ends) == 2 * len(ALL)
    assert nominal.values == {a.key: a.nominal for a in ALL}
    for point in ends:
        assert changed(point.values, nominal.values) == [point.varied]
        a = next(a for a in ALL if a.key == point.varied)
        assert point.values[a.key] == pytest.approx(a.low if point.level == "low" else a.high)


def test_oat_can_be_limited_to_some_groups() -> None:
    design = build_design(ALL, ["oat"], [[]], 0, 4, 0, oat_groups=["turns"])
    assert [p.varied for p in design.points] == [
        None,
        *[a.key for a in (TRACK, COAST) for _ in "lh"],
    ]
    assert design.points[0].values == {a.key: a.nominal for a in ALL}
    with pytest.raises(ConfigError, match="tyres"):
        build_design(ALL, ["oat"], [[]], 0, 4, 0, oat_groups=["tyres"])


@pytest.mark.parametrize("groups", [False, True])
def test_each_morris_step_moves_one_factor_within_its_range(groups: bool) -> None:
    design = build_design(ALL, ["morris"], [[]], 4, 4, 7, groups=groups)
    factors = {a.group if groups else a.key for a in ALL}
    assert len(design.points) == 4 * (len(factors) + 1)
    by_key = {a.key: a for a in ALL}
    for p in design.points:
        for key, v in p.values.items():
            assert by_key[key].low - 1e-9 <= v <= by_key[key].high + 1e-9
        assert float(p.values[DEAD.key]).is_integer()
    for prev, point in zip(design.points, design.points[1:], strict=False):
        if prev.trajectory != point.trajectory:
            continue
        moved = {by_key[k].group if groups else k for k in changed(point.values, prev.values)}
        assert len(moved) <= 1  # a rounded integer step may move nothing
        moved_x = [i for i, (a, b) in enumerate(zip(point.x, prev.x, strict=True)) if a != b]
        names = {ALL[i].group if groups else ALL[i].key for i in moved_x}
        assert len(names) == 1


def test_a_job_carries_every_value_tied_keys_included_and_its_cartesian_choices() -> None:
    design = build_design(ALL, ["oat"], [["maze=lab1"], ["maze=lab2"]], 0, 4, 0)
    jobs = design.job_overrides()
    assert len(jobs) == 2 * len(design.points)
    first = jobs[0]
    assert first[0] == "maze=lab1" and "robot.sensors.1.y_m=-0.03" in first
    assert "robot.motors.dead_zone_duty=25" in first
    assert "lighting.ambient_td_us=100000.0" in first  # log scale, the nominal exactly


def test_a_swept_key_that_the_design_varies_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"robot\.wheel_track_m"):
        build_design(ALL, ["oat"], [["robot.wheel_track_m=0.09"]], 0, 4, 0)
    with pytest.raises(ConfigError, match="methods"):
        build_design(ALL, ["sobol"], [[]], 0, 4, 0)
    with pytest.raises(ConfigError, match="levels"):
        build_design(ALL, ["morris"], [[]], 2, 3, 0)


def fake_study(tmp_path: Path, response: str) -> Path:
    """A sweep directory with design.json and a results table whose outcome is a known
    function of the track (success below 0.0895 m) for controller=paper, always success
    for yaw_tolerant; five runs per point and controller."""
    design = build_design(ALL, ["oat", "morris"], [[]], 6, 4, 3)
    rows = []
    job = 0
    for point in design.points:
        for controller in ("paper", "yaw_tolerant"):
            for maze in range(5):
                track = point.values[TRACK.key]
                ok = controller == "yaw_tolerant" or track < 0.0895
                rows.append(
                    {
                        "job": f"{job}_x",
                        "controller": controller,
                        "maze": f"lab{maze + 1}",
                        "outcome": "reached_target" if ok else response,
                        **point.values,
                    }
                )
                job += 1
    design.jobs = [{"job": i, "point": i // 10, "cartesian": 0} for i in range(job)]
    design.write(tmp_path)
    pd.DataFrame(rows).to_csv(tmp_path / "results.csv", index=False)
    return tmp_path


def test_the_analysis_finds_the_one_assumption_that_matters(tmp_path: Path) -> None:
    sweep = fake_study(tmp_path, "front_stop")
    design = load_design(sweep)
    points = per_point(pd.read_csv(sweep / "results.csv"), design)
    oat = oat_effects(points, design, SUCCESS)
    paper = oat[oat["controller"] == "paper"].set_index("assumption")
    assert paper.loc[TRACK.key, "success_at_low"] == 1.0
    assert paper.loc[TRACK.key, "success_at_high"] == 0.0
    assert paper.drop(index=TRACK.key)["effect"].eq(0).all()
    morris = morris_indices(points, design, "front_stop")
    m = morris[morris["controller"] == "paper"].set_index("factor")
    assert m["mu_star"].idxmax() == TRACK.key and m.loc[TRACK.key, "mu_star"] > 0
    assert m.drop(index=TRACK.key)["mu_star"].eq(0).all()
    yaw = morris_indices(points, design, SUCCESS)
    assert yaw[yaw["controller"] == "yaw_tolerant"]["mu_star"].eq(0).all()
    good = reliable_points(points, "paper")
    assert len(good) and (good[SUCCESS] >= 0.95).all()


@pytest.fixture(scope="module")
def small_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One assumption, OAT and 2 Morris trajectories, the literal controller on lab1."""
    sweep = tmp_path_factory.mktemp("study") / "sweep"
    proc = python_m(
        "mazebot_lab",
        "-m",
        "+experiment=sensitivity",
        ENTRIES,
        "controller=paper",
        "maze=lab1",
        "hydra/launcher=basic",
        "backend.max_sim_time_s=4",
        f"hydra.sweep.dir={sweep}",
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return sweep


def test_the_sweep_records_every_design_job_with_its_values(small_study: Path) -> None:
    design = json.loads((small_study / "design.json").read_text())
    table = pd.read_csv(small_study / "results.csv")
    # OAT: the nominal and both ends; Morris: 2 trajectories of 2 points
    assert len(design["points"]) == 3 + 4 and len(table) == 7
    assert set(table["outcome"]) <= {"reached_target", "front_stop", "timeout", "collision"}
    values = {p["point"]: p["values"] for p in design["points"]}
    for _, row in table.iterrows():
        point = values[int(str(row["job"]).split("_")[0])]
        assert row["robot.sensors.0.y_m"] == pytest.approx(point["robot.sensors.0.y_m"])
        assert row["robot.sensors.1.y_m"] == pytest.approx(-point["robot.sensors.0.y_m"])
    pages = {page.name: page for page in build_report(small_study)}
    assert set(pages) == {"sweep_report", "sensitivity"}  # any sweep's page, and the study's
    page = pages["sensitivity"]
    html = page.html.read_text()
    assert "robot.sensors.0.y_m" in html and "mu_star" in html and "data:image/png" in html


def test_a_dry_run_composes_and_records_every_job(tmp_path: Path) -> None:
    proc = python_m(
        "mazebot_lab",
        "-m",
        "+experiment=sensitivity",
        ENTRIES,
        "assumptions.study.methods=[oat]",
        "maze=lab2",
        "dry_run=true",
        "hydra/launcher=basic",
        f"hydra.sweep.dir={tmp_path}",
    )
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(tmp_path / "results.csv")
    assert len(table) == 3 * 2 and set(table["outcome"]) == {"planned"}
    assert set(table["controller"]) == {"paper", "yaw_tolerant"}
