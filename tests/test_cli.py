"""The command line as a user meets it: exit statuses, one-line errors, summary.json."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from subprocesses import clean_env, python_m

ROOT = Path(__file__).resolve().parents[1]


def cli(
    tmp_path: Path, *overrides: str, cwd: Path | None = None
) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "MAZEBOT_DEBUG")}
    return subprocess.run(
        [sys.executable, "-m", "mazebot_lab", f"hydra.run.dir={tmp_path / 'run'}", *overrides],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        env=env,
        timeout=120,
    )


def summary(tmp_path: Path) -> dict[str, object]:
    data = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert isinstance(data, dict)
    return data


def assert_bad_input(proc: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_dry_run_plans_and_converts(tmp_path: Path) -> None:
    proc = cli(tmp_path, "maze=lab3", "dry_run=true")
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert s["outcome"] == "planned"
    cells = s["planned_cells"]
    assert isinstance(cells, list) and cells[0] == s["start"] and cells[-1] == s["target"]
    actions = s["actions"]
    assert isinstance(actions, list) and len(actions) == len(cells) and actions[-1] == 4
    assert s["heading"] in ("N", "E", "S", "W")
    assert "lab3" in proc.stdout and "planned" in proc.stdout


def test_task_overrides(tmp_path: Path) -> None:
    proc = cli(
        tmp_path,
        "maze=lab1",
        "task.start=[0,0]",
        "task.heading=E",
        "task.target=[3,3]",
        "dry_run=true",
    )
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert (s["start"], s["heading"], s["target"]) == ([0, 0], "E", [3, 3])


def test_maze_file_defaults_to_s_facing_open_side_and_the_central_goal(tmp_path: Path) -> None:
    maze = tmp_path / "m.txt"
    maze.write_text(
        "o---o---o---o\n"
        "|       | G |\n"
        "o   o   o   o\n"
        "|   |   |   |\n"
        "o   o---o   o\n"
        "| S         |\n"
        "o---o---o---o\n"
    )
    proc = cli(tmp_path, "maze=file", f"maze.path={maze}", "dry_run=true")
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert (s["start"], s["heading"], s["target"]) == ([0, 0], "N", [2, 2])


def test_missing_maze_file(tmp_path: Path) -> None:
    assert_bad_input(
        cli(tmp_path, "maze=file", "maze.path=nowhere.txt", "dry_run=true"), "nowhere.txt"
    )


def test_open_maze_names_cell_and_side(tmp_path: Path) -> None:
    maze = tmp_path / "open.txt"
    maze.write_text("o---o---o\n|       |\no   o---o\n|        \no---o---o\n")
    assert_bad_input(
        cli(tmp_path, "maze=file", f"maze.path={maze}", "dry_run=true"), "(1, 0)", "east"
    )


def test_one_sided_wall_names_both_cells(tmp_path: Path) -> None:
    maze = tmp_path / "one_sided.num"
    # 2 x 1: cell (0,0) says east is closed, cell (1,0) says west is open
    maze.write_text("0 0 1 1 1 1\n1 0 1 1 1 0\n")
    assert_bad_input(
        cli(tmp_path, "maze=file", f"maze.path={maze}", "dry_run=true"), "(0, 0)", "(1, 0)"
    )


def test_unreadable_maze_file(tmp_path: Path) -> None:
    maze = tmp_path / "garbage.txt"
    maze.write_bytes(b"\x00\xff\xfe not a maze")
    proc = cli(tmp_path, "maze=file", f"maze.path={maze}", "dry_run=true")
    assert_bad_input(proc)


def test_start_outside_the_maze(tmp_path: Path) -> None:
    assert_bad_input(
        cli(tmp_path, "maze=lab1", "task.start=[9,0]", "dry_run=true"), "task.start", "[9, 0]"
    )


def test_target_outside_the_maze(tmp_path: Path) -> None:
    assert_bad_input(
        cli(tmp_path, "maze=lab1", "task.target=[0,-1]", "dry_run=true"), "task.target"
    )


def test_unreachable_target(tmp_path: Path) -> None:
    maze = tmp_path / "split.txt"
    maze.write_text("o---o---o---o\n|       |   |\no---o---o---o\n")
    proc = cli(tmp_path, "maze=file", f"maze.path={maze}", "task.target=[2,0]", "dry_run=true")
    assert_bad_input(proc, "unreachable", "[2, 0]")


def test_bad_planner_entry(tmp_path: Path) -> None:
    proc = cli(
        tmp_path,
        "planner=student",
        "planner.entry=tests/data/planners/missing.py:plan",
        "dry_run=true",
    )
    assert_bad_input(proc, "missing.py")


def test_student_planner_without_entry(tmp_path: Path) -> None:
    assert_bad_input(cli(tmp_path, "planner=student", "dry_run=true"), "planner.entry")


def test_unknown_key_and_bad_type(tmp_path: Path) -> None:
    assert_bad_input(cli(tmp_path, "maze.sizee=3", "dry_run=true"), "sizee")
    assert_bad_input(cli(tmp_path, "seed=abc", "dry_run=true"), "abc")
    assert_bad_input(cli(tmp_path, "maze=lab99", "dry_run=true"), "lab99")


def test_invalid_student_plan_is_an_outcome_not_a_crash(tmp_path: Path) -> None:
    # lab1 has a partition between (0, 0) and (1, 0); the routine walks east through it
    proc = cli(
        tmp_path,
        "maze=lab1",
        "task.start=[0,0]",
        "task.target=[3,0]",
        "planner=student",
        "planner.entry=tests/data/planners/through_wall.py:plan",
        "dry_run=true",
    )
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert s["outcome"] == "invalid_plan"
    assert isinstance(s["reason"], str) and "partition" in s["reason"]


def test_student_planner_that_raises(tmp_path: Path) -> None:
    proc = cli(
        tmp_path,
        "planner=student",
        "planner.entry=tests/data/planners/raises.py:plan",
        "dry_run=true",
    )
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert s["outcome"] == "invalid_plan" and "raised" in str(s["reason"])


@pytest.mark.parametrize("planner", ["bfs", "dijkstra", "astar"])
def test_builtin_planners_give_shortest_paths(tmp_path: Path, planner: str) -> None:
    proc = cli(tmp_path, "maze=lab5", f"planner={planner}", "dry_run=true")
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert len(s["planned_cells"]) == s["shortest_path_cells"] + 1  # type: ignore[operator, arg-type]


@pytest.mark.parametrize(
    ("override", "line"),
    [
        ("+lightning=sunlight", "unknown key 'lightning': RunConfig has no such field"),
        ("+maze.sizee=3", "unknown key 'maze.sizee': MazeConfig has no such field"),
        ("seed=-1", "seed=-1 is outside its range [0, inf)"),
        ("backend.link.loss_rate=2.0", "backend.link.loss_rate=2.0 is outside its range [0, 1]"),
        ("backend.max_sim_time_s=-5", "backend.max_sim_time_s=-5.0 is outside its range (0, inf)"),
        ("task.max_replans=-1", "task.max_replans=-1 is outside its range [0, inf)"),
        ("planner.timeout_s=0", "planner.timeout_s=0.0 is outside its range (0, inf)"),
    ],
)
def test_an_added_key_or_a_value_out_of_range_is_refused_in_a_dry_run(
    tmp_path: Path, override: str, line: str
) -> None:
    proc = cli(tmp_path, override, "dry_run=true")
    assert_bad_input(proc, line)
    assert proc.stderr.startswith(f"error: {line}")
    assert not (tmp_path / "run" / "summary.json").exists()


def test_an_added_key_gets_the_nearest_field_suggested(tmp_path: Path) -> None:
    assert_bad_input(
        cli(tmp_path, "+lightning=sunlight", "dry_run=true"), "did you mean 'lighting'"
    )


def test_a_run_directory_that_cannot_be_made_is_bad_input(tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("")
    proc = cli(tmp_path, f"hydra.run.dir={tmp_path / 'a_file' / 'run'}", "dry_run=true")
    assert_bad_input(proc, "cannot make the run directory", "Not a directory")


def test_a_run_directory_that_holds_a_run_is_refused_unless_overwritten(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.mcap").write_bytes(b"an old run's log")
    (run / "notes.txt").write_text("the user's own file")
    assert_bad_input(cli(tmp_path, "dry_run=true"), "already holds a run (run.mcap)", "overwrite")
    proc = cli(tmp_path, "dry_run=true", "overwrite=true")
    assert proc.returncode == 0, proc.stderr
    assert summary(tmp_path)["outcome"] == "planned"
    assert not (run / "run.mcap").exists()  # no old log beside the new summary
    assert (run / "notes.txt").read_text() == "the user's own file"


def test_a_planner_program_plans_the_run(tmp_path: Path) -> None:
    command = f"{sys.executable} tests/data/planners/protocol_bfs.py"
    proc = cli(
        tmp_path, "maze=lab5", "planner=process", f"planner.command='{command}'", "dry_run=true"
    )
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert s["planner"] == "process" and s["outcome"] == "planned"
    assert len(s["planned_cells"]) == s["shortest_path_cells"] + 1  # type: ignore[operator, arg-type]


def test_a_looping_student_planner_is_an_invalid_plan_after_its_timeout(tmp_path: Path) -> None:
    (tmp_path / "loops.py").write_text(
        "def plan(a, s, t):\n    while True:\n        print('searching')\n"
    )
    proc = cli(
        tmp_path,
        "planner=student",
        f"planner.entry={tmp_path / 'loops.py'}:plan",
        "planner.timeout_s=2",
        "dry_run=true",
    )
    assert proc.returncode == 0, proc.stderr
    s = summary(tmp_path)
    assert s["outcome"] == "invalid_plan"
    entry = f"{tmp_path / 'loops.py'}:plan"
    assert s["reason"] == f"planner '{entry}' took longer than 2 s (its last output: searching)"
    assert "searching\n" not in proc.stdout  # its output went to the file, not the terminal
    assert (tmp_path / "run" / "planner_output.txt").stat().st_size > 0


# ------------------------------------------------------------------ logs: replay, signals, report


@pytest.fixture(scope="module")
def driven(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A driven, recorded lab1 run that reaches its target."""
    out = tmp_path_factory.mktemp("driven") / "lab1"
    proc = python_m("mazebot_lab", "maze=lab1", f"hydra.run.dir={out}")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text())["outcome"] == "reached_target"
    return out


def test_a_truncated_log_replays_with_its_task_and_no_invented_outcome(
    driven: Path, tmp_path: Path
) -> None:
    recorded = json.loads((driven / "summary.json").read_text())
    log = driven / "run.mcap"
    whole = tmp_path / "whole"
    proc = python_m("mazebot_lab", "backend=replay", f"backend.log={log}", f"hydra.run.dir={whole}")
    assert proc.returncode == 0, proc.stderr
    s = json.loads((whole / "summary.json").read_text())
    for key in ("outcome", "start", "heading", "target", "final_cell"):
        assert s[key] == recorded[key], key
    data = (driven / "run.mcap").read_bytes()
    cut = tmp_path / "cut" / "run.mcap"  # a copy elsewhere: no summary.json beside it
    cut.parent.mkdir()
    cut.write_bytes(data[: len(data) * 6 // 10])
    proc = python_m("mazebot_lab.replay", str(cut))
    assert proc.returncode in (0, 1), proc.stderr
    head = proc.stdout.splitlines()[0]
    assert "(truncated log: its whole ticks)" in head
    assert head.endswith("recorded outcome unknown (not in the log, and no summary.json beside it)")
    out = tmp_path / "replayed"
    proc = python_m("mazebot_lab", "backend=replay", f"backend.log={cut}", f"hydra.run.dir={out}")
    assert proc.returncode == 0, proc.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["outcome"] == "unknown" and not s["reached_target"]
    assert s["reason"] == "the log does not record how its run ended (it is truncated)"
    assert (s["start"], s["heading"], s["target"]) == (
        recorded["start"],
        recorded["heading"],
        recorded["target"],
    )
    assert s["final_cell"] is not None and s["final_cell"] != recorded["final_cell"]


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_run_stopped_by_a_signal_writes_its_summary(
    tmp_path: Path, signum: int, status: int
) -> None:
    run = tmp_path / "run"
    # every link message lost: the robot waits in its start cell for the whole sim time
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mazebot_lab",
            "maze=lab5",
            "backend.link.loss_rate=1.0",
            "backend.max_sim_time_s=3000",
            f"hydra.run.dir={run}",
        ],
        cwd=ROOT,
        env=clean_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not (run / "run.mcap").exists() and time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before its log was opened"
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == status, stderr
    assert stderr.strip().splitlines()[-1] == f"interrupted by {signal.Signals(signum).name}"
    s = summary(tmp_path)
    assert s["outcome"] == "interrupted"
    assert s["reason"] == f"stopped by {signal.Signals(signum).name}"
    assert 0 < s["sim_time_s"] < 3000  # type: ignore[operator]
    assert s["frames"] > 0  # type: ignore[operator]
    assert s["final_cell"] == s["start"] == [0, 0]


@pytest.mark.parametrize(
    ("overrides", "what"),
    [
        (("dry_run=true",), "is a dry run: it has no run.mcap to report on"),
        (
            ("planner=student", "planner.entry=tests/data/planners/wrong_end.py:plan"),
            "is a run whose plan was invalid: it has no run.mcap to report on",
        ),
    ],
)
def test_report_on_a_run_without_a_log_is_one_error_line(
    tmp_path: Path, overrides: tuple[str, ...], what: str
) -> None:
    assert cli(tmp_path, *overrides).returncode == 0
    proc = python_m("mazebot_lab.report", str(tmp_path / "run"))
    assert proc.returncode == 2
    assert (
        proc.stderr == f"error: '{tmp_path / 'run'}' {what} (only driven, recorded runs have one)\n"
    )


def test_report_on_a_folder_that_is_neither_run_nor_sweep(tmp_path: Path) -> None:
    proc = python_m("mazebot_lab.report", str(tmp_path))
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"error: '{tmp_path}' is neither a run directory")


@pytest.mark.slow
def test_a_killed_runs_log_gets_the_run_report(driven: Path, tmp_path: Path) -> None:
    killed = tmp_path / "killed"  # SIGKILL: a log and no summary.json
    killed.mkdir()
    (killed / "run.mcap").write_bytes((driven / "run.mcap").read_bytes())
    proc = python_m("mazebot_lab.report", str(killed), timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (killed / "report" / "run_report.html").stat().st_size > 10_000
