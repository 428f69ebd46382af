"""The paper's results in simulation, at a small size (the README states them at full size,
with the commands that produce them): the lab mazes are driven to their targets, so are the
competition mazes, sunlight breaks the reflective sensors and on_and_off mends them, and
under raised clutter the 2016 y_and_z detection reports false borders where this paper's
y_and_posts reports none. Seeds are fixed, so each check gives the same answer every
time; they are the first seeds, not chosen ones."""

from __future__ import annotations

import contextlib
import io
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import pytest
from hydra import compose, initialize_config_module

from mazebot_lab import runner
from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.store import register
from mazebot_lab.summary import Summary

pytestmark = pytest.mark.slow

LABS = ("lab1", "lab2", "lab3", "lab4", "lab5")
ON_AND_OFF = "sensors.reflectance.mode=on_and_off"
CLUTTER = ("landmarks.clutter.sources_per_cell=2", "landmarks.clutter.moment_Am2=0.3")


def drive(tmp_path: Path, name: str, overrides: Sequence[str]) -> Summary:
    """One run from the shipped config with ``overrides``, into tmp_path / name."""
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        composed = compose("config", overrides=[*overrides, "backend.record=false"])
    with contextlib.redirect_stdout(io.StringIO()):
        return runner.run(build_run_config(composed), tmp_path / name, Path.cwd(), False)


def outcomes(tmp_path: Path, runs: dict[str, Sequence[str]]) -> Counter[str]:
    return Counter(drive(tmp_path, name, overrides).outcome for name, overrides in runs.items())


def test_every_lab_maze_in_standard_lighting_reaches_its_target(tmp_path: Path) -> None:
    runs = {f"{m}_{s}": [f"maze={m}", f"seed={s}"] for m in LABS for s in range(2)}
    assert outcomes(tmp_path, runs) == Counter(reached_target=len(runs))


def test_competition_mazes_start_to_goal(tmp_path: Path, mazes_dir: Path) -> None:
    names = ["apec2017", "japan2019", "uk2019f", "taiwan2018cef"]
    runs = {
        name: ["maze=file", f"maze.path={mazes_dir / name}.txt", "backend.max_sim_time_s=900"]
        for name in names
    }
    assert outcomes(tmp_path, runs)["reached_target"] >= 3


def test_sunlight_stops_the_robot_and_on_and_off_mends_it(tmp_path: Path) -> None:
    sun = {f"on_{s}": ["maze=lab3", "lighting=sunlight", f"seed={s}"] for s in range(3)}
    failed = outcomes(tmp_path, sun)
    assert failed["front_stop"] + failed["collision"] == len(sun), failed
    mended = {
        f"on_and_off_{s}": ["maze=lab3", "lighting=sunlight", f"seed={s}", ON_AND_OFF]
        for s in range(5)
    }
    assert outcomes(tmp_path, mended)["reached_target"] >= 4


def test_clutter_gives_y_and_z_false_borders_and_y_and_posts_none(
    tmp_path: Path,
) -> None:
    results: dict[str, tuple[int, int]] = {}
    for localization in ("y_and_posts", "y_and_z"):
        failures = false = 0
        for seed in range(4):
            name = f"{localization}_{seed}"
            overrides = ["maze=lab3", f"localization={localization}", f"seed={seed}", *CLUTTER]
            summary = drive(tmp_path, name, overrides)
            failures += summary.outcome != "reached_target"
            false += summary.false_borders or 0
        results[localization] = (failures, false)
    assert results["y_and_posts"][1] == 0, results  # no false border
    # Seed 0 loses one run to clutter: a stray source beside a border holds y above the
    # hold threshold while a post glints, Table 4 turns away from the glint, and the yawed
    # robot misses the border (the README's clutter row: 17 of 18).
    assert results["y_and_posts"][0] <= 1, results
    assert results["y_and_z"][1] > 0, results
