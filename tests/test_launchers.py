"""Sweeps in parallel, on a cluster or here: launcher configs, experiment configs, job dirs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_module
from omegaconf import DictConfig

from mazebot_lab.config.store import register

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("*.yaml"))
JOBLIB = "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"
SLURM = "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"


def composed(*overrides: str) -> DictConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=True)


def sweep(cwd: Path, *overrides: str) -> subprocess.Popen[str]:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.Popen(
        [sys.executable, "-m", "mazebot_lab", "-m", *overrides],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        env=env,
    )


def finished(proc: subprocess.Popen[str]) -> str:
    out, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err
    return out


def test_joblib_runs_as_many_jobs_at_once_as_there_are_cores() -> None:
    launcher = composed("hydra/launcher=joblib").hydra.launcher
    assert launcher._target_ == JOBLIB
    assert launcher.n_jobs == -1  # joblib's "all cores"


def test_slurm_config_has_the_keys_a_user_edits() -> None:
    launcher = composed("hydra/launcher=slurm", "hydra.launcher.partition=gpu").hydra.launcher
    assert launcher._target_ == SLURM
    assert launcher.partition == "gpu"
    assert (launcher.timeout_min, launcher.cpus_per_task, launcher.mem_gb) == (30, 1, 2)
    # the plugin's own name keeps working, with the plugin's defaults
    assert composed("hydra/launcher=submitit_slurm").hydra.launcher._target_ == SLURM


def test_a_misspelt_launcher_key_fails_at_composition() -> None:
    with pytest.raises(Exception, match="partitoin"):
        composed("hydra/launcher=slurm", "hydra.launcher.partitoin=gpu")


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_each_experiment_composes_as_a_parallel_sweep(name: str) -> None:
    cfg = composed(f"+experiment={name}")
    assert cfg.hydra.launcher._target_ == JOBLIB
    params = cfg.hydra.sweeper.params
    assert "," in "".join(str(v) for v in params.values())  # it sweeps something
    assert name in cfg.hydra.sweep.dir


def test_the_studies_sweep_what_they_study() -> None:
    assert EXPERIMENTS == [
        "calibration",
        "competition_mazes",
        "lighting_study",
        "localization_study",
        "paper_region",
        "paper_results",
        "planner_grading",
        "sensitivity",
    ]
    lighting = composed("+experiment=lighting_study").hydra.sweeper.params
    assert set(lighting["lighting"].split(",")) == {"dark", "standard", "office", "sunlight"}
    localization = composed("+experiment=localization_study").hydra.sweeper.params
    assert set(localization["localization"].split(",")) == {"y_and_posts", "y_and_z"}
    assert {"landmarks.clutter.sources_per_cell", "landmarks.clutter.moment_Am2"} <= set(
        localization
    )
    paper = composed("+experiment=paper_results")
    assert paper.hydra.sweeper.params == {"maze": "lab1,lab2,lab3,lab4,lab5", "seed": "range(20)"}
    assert paper.lighting.name == "standard"
    assert composed("+experiment=planner_grading").planner.name == "student"
    competition = composed("+experiment=competition_mazes")
    assert competition.maze.name == "file"
    assert len(competition.hydra.sweeper.params["maze.path"].split(",")) == 22
    region = composed("+experiment=paper_region")
    assert region.controller.name == "paper" and region.lighting.name == "standard"
    grid = region.hydra.sweeper.params
    assert len(grid["robot.magnetometer_x_m"].split(",")) == 5
    assert len(grid["sensors.reflectance.post_glint_range_m"].split(",")) == 5


# A tiny version of each study: one value per swept key but one, one seed, a short run.
TINY = {
    "lighting_study": ["lighting=standard", "seed=0"],
    "localization_study": [
        "localization=y_and_z",
        "landmarks.clutter.sources_per_cell=2",
        "landmarks.clutter.moment_Am2=0.2",
        "seed=0,1",
    ],
    "planner_grading": ["maze=lab1,lab2", "planner.entry=mazebot_lab.planning.builtin:bfs"],
    "calibration": ["maze=lab1", "seed=0,1"],
    "paper_results": ["maze=lab1", "seed=0,1"],
    "paper_region": [
        "robot.magnetometer_x_m=0.031",
        "sensors.reflectance.post_glint_range_m=0.05,0.15",
        "maze=lab1",
        "seed=0",
    ],
    "competition_mazes": [
        "maze.path=../shared/mazes/apec2017.txt,../shared/mazes/japan2018.txt",
        "seed=0",
    ],
    # a design: the nominal and the two ends of one assumption
    "sensitivity": [
        "assumptions.entries=[{key: robot.wheel_track_m, low: 0.085, high: 0.095}]",
        "assumptions.study.methods=[oat]",
        "controller=paper",
        "maze=lab1",
    ],
}
JOBS = {"sensitivity": 3}  # the others: 2


@pytest.mark.slow
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_a_tiny_version_of_each_experiment_runs(tmp_path: Path, name: str) -> None:
    if name == "competition_mazes" and not (ROOT.parent / "shared" / "mazes").is_dir():
        pytest.skip("the shared competition mazes are not beside the project (../shared/mazes)")
    proc = sweep(
        ROOT,
        f"+experiment={name}",
        *TINY[name],
        "backend.max_sim_time_s=2",
        f"hydra.sweep.dir={tmp_path}",
    )
    finished(proc)
    table = pd.read_parquet(tmp_path / "results.parquet")
    assert len(table) == JOBS.get(name, 2)
    assert "error" not in set(table["outcome"]), table["error"].tolist()
    assert set(table["experiment"]) == {name}


@pytest.mark.slow
def test_submitit_runs_a_sweep_in_its_local_mode(tmp_path: Path) -> None:
    proc = sweep(
        ROOT,
        "hydra/launcher=submitit_local",
        "hydra.launcher.timeout_min=5",
        "maze=lab1,lab2",
        "dry_run=true",
        f"hydra.sweep.dir={tmp_path}",
    )
    out = finished(proc)
    table = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(table["maze"]) == ["lab1", "lab2"]
    assert set(table["outcome"]) == {"planned"}
    assert (tmp_path / ".submitit").is_dir()  # the jobs went through submitit
    assert "sweep: 2 jobs" in out


@pytest.mark.slow
def test_no_two_jobs_share_a_directory(tmp_path: Path) -> None:
    # Two sweeps started together, each with two jobs whose overrides are identical.
    procs = [sweep(tmp_path, "seed=1,1", "maze=lab1", "dry_run=true") for _ in range(2)]
    for proc in procs:
        finished(proc)
    sweeps = sorted(p.parent for p in tmp_path.glob("multirun/*/*/results.csv"))
    assert len(sweeps) == 2
    jobs = [job for s in sweeps for job in s.glob("*/summary.json")]
    assert len(jobs) == 4 and len({j.parent for j in jobs}) == 4
    for s in sweeps:
        assert sorted(p.name for p in s.iterdir() if p.is_dir()) == [
            "0_dry_run=True,maze=lab1,seed=1",
            "1_dry_run=True,maze=lab1,seed=1",
        ]


def test_the_pool_launcher_has_a_worker_per_core_by_default() -> None:
    launcher = composed("hydra/launcher=pool").hydra.launcher
    assert launcher._target_ == "hydra_plugins.mazebot_lab_launchers.pool.PoolLauncher"
    assert launcher.n_jobs == -1


@pytest.mark.slow
def test_the_pool_launcher_runs_a_sweep_as_the_basic_launcher_does(tmp_path: Path) -> None:
    """The same jobs on forked workers and one after another: the same numbered job
    directories with their .hydra files, and the same table but for the wall times."""
    jobs = ("maze=lab1", "seed=0,1,2", "backend.max_sim_time_s=4")
    tables = {}
    for launcher in ("pool", "basic"):
        out = finished(sweep(ROOT, *jobs, f"hydra/launcher={launcher}",
                             f"hydra.sweep.dir={tmp_path / launcher}"))  # fmt: skip
        assert "sweep: 3 jobs" in out
        tables[launcher] = pd.read_csv(tmp_path / launcher / "results.csv").drop(
            columns=["wall_time_s"]
        )
        for job in ("0_backend.max_sim_time_s=4,maze=lab1,seed=0", "2_backend.max_sim_time_s=4,"
                    "maze=lab1,seed=2"):  # fmt: skip
            hydra = tmp_path / launcher / job / ".hydra"
            assert {p.name for p in hydra.iterdir()} == {
                "config.yaml", "hydra.yaml", "overrides.yaml"
            }  # fmt: skip
    pd.testing.assert_frame_equal(tables["pool"], tables["basic"])


@pytest.mark.slow
def test_a_job_that_does_not_compose_is_recorded_on_the_pool_launcher(tmp_path: Path) -> None:
    proc = sweep(ROOT, "maze=lab1", "seed=0,abc,2", "dry_run=true", "hydra/launcher=pool",
                 f"hydra.sweep.dir={tmp_path}")  # fmt: skip
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 1 and "1 of 3 sweep jobs could not run" in err  # as on joblib
    table = pd.read_csv(tmp_path / "results.csv").sort_values("job")
    assert table["outcome"].tolist() == ["planned", "error", "planned"]
    assert "abc" in table["error"].iloc[1]


def test_a_pool_of_no_workers_is_refused_naming_the_value(tmp_path: Path) -> None:
    proc = sweep(ROOT, "maze=lab1", "seed=0,1", "dry_run=true", "hydra/launcher=pool",
                 "hydra.launcher.n_jobs=0", f"hydra.sweep.dir={tmp_path}")  # fmt: skip
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    assert "hydra.launcher.n_jobs=0" in err and "Traceback" not in err
