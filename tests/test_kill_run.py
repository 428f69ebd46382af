"""A killed run keeps its log: after SIGKILL all but about the last wall second survives
recovery; SIGTERM and SIGINT close the file properly (exit status 143 and 130).

The runs drop every link message (``backend.link.loss_rate=1.0``): the robot waits for a
plan in its start cell, and the run lasts its whole sim time, recording every frame, whatever
the controller does in this version. That is what these tests need: a long, steady run.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from mcap.reader import make_reader

from mazebot_lab.backends.replay import replay_log
from mazebot_lab.backends.sim import PROGRESS_EVERY_S
from mazebot_lab.logs.loader import LogReader, load_topic, read_info
from mazebot_lab.logs.topics import CONTROL_STATE

ROOT = Path(__file__).resolve().parents[1]
# The kill comes about 6 wall seconds in (the first progress line, 5 s, and 1.25 s more): at
# the 220 to 250x real time this run goes here (idle), a fifth of the way through, and a
# simulator up to 3.5 times faster still runs until it. (The run is killed, so the length
# costs nothing.)
MAX_SIM_TIME_S = 6000.0
RUN = ("maze=lab5", "backend.link.loss_rate=1.0", f"backend.max_sim_time_s={MAX_SIM_TIME_S}")
KILL_AFTER_PROGRESS_S = 1.25  # wall seconds from the progress line to the kill
PROGRESS = re.compile(r"\.\.\. sim\s+(?P<t_s>\d+(\.\d+)?) s")


class Run:
    """A run in a child process; its stderr lines are collected with their arrival time."""

    def __init__(self, run_dir: Path) -> None:
        env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
        self.log = run_dir / "run.mcap"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "mazebot_lab", *RUN, f"hydra.run.dir={run_dir}"],
            cwd=ROOT,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.lines: list[tuple[float, str]] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.lines.append((time.monotonic(), line))

    def wait_for(self, ready: Callable[[], bool], what: str, timeout_s: float = 60.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not ready():
            if self.proc.poll() is not None:
                pytest.fail(f"the run ended (status {self.proc.returncode}) before {what}")
            if time.monotonic() > deadline:
                self.proc.kill()
                pytest.fail(f"no {what} within {timeout_s} s")
            time.sleep(0.01)

    def first_progress(self) -> tuple[float, float]:
        """(arrival time, sim time in s) of the first progress line."""
        for at, line in self.lines:
            match = PROGRESS.search(line)
            if match:
                return at, float(match["t_s"])
        raise LookupError("no progress line yet")

    def stderr(self) -> str:
        self._reader.join(timeout=5)
        return "".join(line for _, line in self.lines)


def has_progress(run: Run) -> bool:
    try:
        run.first_progress()
    except LookupError:
        return False
    return True


@pytest.mark.slow
def test_sigkill_halfway_keeps_all_but_the_last_second(tmp_path: Path) -> None:
    run = Run(tmp_path / "run")
    run.wait_for(lambda: has_progress(run), "progress line")
    progress_at, progress_sim_s = run.first_progress()
    time.sleep(max(0.0, progress_at + KILL_AFTER_PROGRESS_S - time.monotonic()))
    assert run.proc.poll() is None, "the run ended before the kill: make MAX_SIM_TIME_S longer"
    killed_at = time.monotonic()
    run.proc.send_signal(signal.SIGKILL)
    assert run.proc.wait(timeout=10) == -signal.SIGKILL
    assert read_info(run.log).truncated

    recovered = tmp_path / "recovered.mcap"
    proc = subprocess.run(
        [sys.executable, "-m", "mazebot_lab.logs", "recover", str(run.log), str(recovered)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    state = load_topic(recovered, CONTROL_STATE)
    last_s = float(state.index[-1])
    assert len(state) == round(last_s * 20) + 1  # every tick up to the last, at 20 Hz

    # The progress line comes PROGRESS_EVERY_S of wall time after the loop started: the
    # simulator's speed in this very run. The line was printed no later than it arrived, so
    # the sim had reached progress_sim_s at least KILL_AFTER_PROGRESS_S before the kill.
    speed = progress_sim_s / PROGRESS_EVERY_S  # sim s per wall s
    reached_s = progress_sim_s + speed * (killed_at - progress_at)
    lost_wall_s = (reached_s - last_s) / speed
    print(
        f"speed {speed:.0f}x real time, killed at sim ~{reached_s:.1f} s of {MAX_SIM_TIME_S}, "
        f"recovered up to {last_s:.2f} s: lost about {lost_wall_s:.2f} s of wall time (estimate)"
    )
    assert reached_s < 0.9 * MAX_SIM_TIME_S, "killed near the end: make MAX_SIM_TIME_S longer"
    assert last_s >= progress_sim_s, (
        f"lost more than {KILL_AFTER_PROGRESS_S} s: recovered up to {last_s} s, but the sim "
        f"had reached {progress_sim_s} s {killed_at - progress_at:.2f} s before the kill"
    )
    # The recovered part is a log like any other: the controller's decisions replay.
    report = replay_log(recovered)
    assert report.agreed and report.ticks >= len(state) - 1


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_leave_a_complete_log(
    tmp_path: Path, signum: signal.Signals, status: int
) -> None:
    run = Run(tmp_path / "run")
    # Past the metadata and into the frames: a few 64 KiB chunks are on disk.
    run.wait_for(lambda: run.log.exists() and run.log.stat().st_size > 150_000, "a growing log")
    run.proc.send_signal(signum)
    assert run.proc.wait(timeout=30) == status, run.stderr()
    assert "Traceback" not in run.stderr()
    reader = LogReader(run.log)
    assert sum(1 for _ in reader.records()) > 1000
    assert not reader.truncated  # footer and closing magic written
    with open(run.log, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == read_info(run.log).message_count
    assert replay_log(run.log).agreed
