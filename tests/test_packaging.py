"""The package installs as a wheel that carries conf/ and runs from any directory."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_is_listed_in_pyproject() -> None:
    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in (ROOT / "mazebot_lab").rglob("__init__.py")
    } | {
        "mazebot_lab.conf",
        "mazebot_lab.firmware.core",
        "mazebot_lab.notebooks",
        "hydra_plugins.mazebot_lab_launchers",
    }
    assert found == listed


@pytest.mark.slow
def test_wheel_installs_into_a_fresh_venv_and_runs_from_anywhere(tmp_path: Path) -> None:
    wheel_dir = tmp_path / "wheel"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "-q",
            "-w",
            str(wheel_dir),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    wheels = list(wheel_dir.glob("mazebot_lab-*.whl"))
    assert len(wheels) == 1
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheels[0])], check=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    for command in ([str(py), "-m", "mazebot_lab"], [str(venv / "bin" / "mazebot-lab")]):
        run_dir = elsewhere / command[-1].replace("/", "_")
        proc = subprocess.run(
            [*command, "maze=lab2", "dry_run=true", f"hydra.run.dir={run_dir}"],
            cwd=elsewhere,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert proc.returncode == 0, proc.stderr
        summary = json.loads((run_dir / "summary.json").read_text())
        assert summary["outcome"] == "planned"
        # the installed copy ran, not the source tree
        where = subprocess.run(
            [str(py), "-c", "import mazebot_lab, sys; print(mazebot_lab.__file__)"],
            cwd=elsewhere,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        assert str(venv) in where
    # a sweep: the installed sweeper plugin records a job whose config does not compose
    sweep_dir = elsewhere / "sweep"
    proc = subprocess.run(
        [
            str(py),
            "-m",
            "mazebot_lab",
            "-m",
            "maze=lab1",
            "seed=1,x",
            "dry_run=true",
            f"hydra.sweep.dir={sweep_dir}",
        ],
        cwd=elsewhere,
        capture_output=True,
        text=True,
        timeout=120,
    )
    # the sweep goes on past the bad job, then exits 1 saying how many jobs could not run
    assert proc.returncode == 1, proc.stderr
    assert "1 of 2 sweep jobs could not run" in proc.stderr
    outcomes = sorted(
        json.loads(p.read_text())["outcome"] for p in sweep_dir.glob("*/summary.json")
    )
    assert outcomes == ["error", "planned"]
