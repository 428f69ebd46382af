"""A sweep tells how far it is: jobs done of the total and the running success rate."""

from __future__ import annotations

import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from mazebot_lab.sweep.bar import SweepBar, bar_is_shown
from mazebot_lab.sweep.callback import logging_is_off, sweep_job_count
from mazebot_lab.sweep.progress import Progress, main, sweep_progress, write_total

ROOT = Path(__file__).resolve().parents[1]


def fake_job(sweep_dir: Path, name: str, outcome: str) -> None:
    job = sweep_dir / name
    job.mkdir(parents=True)
    summary = {"outcome": outcome, "reached_target": outcome == "reached_target"}
    (job / "summary.json").write_text(json.dumps(summary))


def test_the_line_gives_jobs_done_of_total_and_the_success_rate() -> None:
    assert Progress(7, 6, 0, 40).line() == "[7/40] 6 reached (86 %)"
    assert Progress(3, 1, 2, None).line() == "[3/?] 1 reached (33 %), 2 errors"
    assert Progress(0, 0, 0, 5).success_rate is None


def test_a_dry_sweep_counts_its_jobs_as_planned_not_as_failed() -> None:
    assert Progress(3, 0, 0, 3, planned=3).line() == "[3/3] 3 planned (dry run)"
    assert Progress(4, 1, 0, 4, planned=2).line() == "[4/4] 1 reached (50 %), 2 planned (dry run)"


def test_progress_counts_finished_jobs_in_the_sweep_directory(tmp_path: Path) -> None:
    write_total(tmp_path, 5)
    fake_job(tmp_path, "0_seed=0", "reached_target")
    fake_job(tmp_path, "1_seed=1", "collision")
    fake_job(tmp_path, "2_seed=2", "error")
    (tmp_path / "3_seed=3").mkdir()  # started, not finished
    (tmp_path / "3_seed=3" / "summary.json").write_text('{"outcome": ')  # being written
    assert sweep_progress(tmp_path) == Progress(done=3, reached=1, errors=1, total=5)


def test_the_job_count_is_the_product_of_the_sweeps() -> None:
    overrides = ["maze=lab1,lab2,lab3", "seed=range(20)", "dry_run=true", "+experiment=x"]
    assert sweep_job_count({}, overrides) == 60
    # the experiment's sweeper params, one of them replaced on the command line
    params = {"lighting": "standard,sunlight", "seed": "range(20)"}
    assert sweep_job_count(params, ["seed=range(2)"]) == 4
    assert sweep_job_count({}, ["maze=glob(lab*)"]) is None  # known only to the sweeper


def test_progress_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "multirun.yaml").write_text("{}\n")  # Hydra's mark of a sweep directory
    fake_job(tmp_path, "0_seed=0", "reached_target")
    assert main([str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip() == "[1/?] 1 reached (100 %)"
    assert main([str(tmp_path / "missing")]) == 2


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["basic", "joblib", "pool"])
def test_a_sweep_prints_its_progress_as_jobs_end(tmp_path: Path, launcher: str) -> None:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mazebot_lab",
            "-m",
            f"hydra.sweep.dir={tmp_path}",
            f"hydra/launcher={launcher}",
            "maze=lab1,lab2",
            "seed=0,1",
            "dry_run=true",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "sweep: 4 jobs" in proc.stdout
    counts = sorted(
        int(m) for m in re.findall(r"^\[(\d)/4\] \1 planned \(dry run\)$", proc.stdout, re.M)
    )
    # jobs that end at the same moment in parallel may print the same count
    assert counts[-1] == 4 and len(counts) == 4


class FakeTerminal(io.StringIO):
    """What tqdm draws on, taken for a terminal."""

    def isatty(self) -> bool:
        return True


def test_on_a_terminal_the_bar_counts_finished_jobs_and_writes_the_lines_above_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_total(tmp_path, 3)
    terminal = FakeTerminal()
    bar = SweepBar(tmp_path, 3, stream=terminal)
    try:
        assert bar.shown and bar_is_shown()
        fake_job(tmp_path, "0_seed=0", "planned")
        fake_job(tmp_path, "1_seed=1", "planned")
        assert bar.update() == Progress(2, 0, 0, 3, planned=2)
        print("a job's own line")  # this process's prints go above the bar, whole
    finally:
        bar.close()
    assert not bar_is_shown()
    drawn = terminal.getvalue()
    assert "sweep: 0/3 jobs" in drawn and "sweep: 2/3 jobs" in drawn
    assert "2 planned (dry run)" in drawn
    out = capsys.readouterr().out.splitlines()
    assert out == ["[2/3] 2 planned (dry run)", "a job's own line"]  # each count once


def test_without_a_terminal_there_is_no_bar_and_nothing_is_redirected(tmp_path: Path) -> None:
    stdout = sys.stdout
    bar = SweepBar(tmp_path, 3, stream=io.StringIO())
    assert not bar.shown and not bar_is_shown() and sys.stdout is stdout
    bar.close()


def test_logging_configured_off_means_no_bar() -> None:
    quiet = OmegaConf.create({"hydra_logging": {"root": {"level": "ERROR"}}, "job_logging": {}})
    loud = OmegaConf.create({"hydra_logging": {"root": {"level": "INFO"}}, "job_logging": None})
    assert logging_is_off(quiet) and not logging_is_off(loud)
    assert logging_is_off(OmegaConf.create({"job_logging": {"root": {"level": 40}}}))


def in_a_terminal(args: list[str]) -> tuple[int, str]:
    """Run ``args`` with a pseudo-terminal (120 columns) as stdin, stdout and stderr."""
    import fcntl
    import pty
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    proc = subprocess.Popen(args, stdin=slave, stdout=slave, stderr=slave, cwd=ROOT, env=env)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # the terminal closed with the process
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(timeout=120), b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
@pytest.mark.parametrize(
    "launcher,logging_off",
    [("basic", False), ("joblib", False), ("pool", False), ("basic", True)],
)
def test_a_sweep_on_a_terminal_shows_a_bar_of_its_jobs(
    tmp_path: Path, launcher: str, logging_off: bool
) -> None:
    args = [sys.executable, "-m", "mazebot_lab", "-m", f"hydra.sweep.dir={tmp_path}"]
    args += [f"hydra/launcher={launcher}", "maze=lab1", "seed=0,1", "dry_run=true"]
    if logging_off:
        args.append("hydra/hydra_logging=disabled")
    code, shown = in_a_terminal(args)
    assert code == 0, shown
    lines = [line.split("\r")[-1] for line in shown.split("\r\n")]
    assert lines.count("[2/2] 2 planned (dry run)") == 1
    if logging_off:
        assert "jobs |" not in shown
        assert lines.count("[1/2] 1 planned (dry run)") == 1  # the jobs' lines, as without a bar
    else:
        assert "sweep: 0/2 jobs |" in shown and "sweep: 2/2 jobs |" in shown
        assert "2/2 jobs |" in shown.split("[2/2] 2 planned (dry run)")[-1]  # drawn after it
