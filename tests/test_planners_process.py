"""Students' planners and planner programs run in a child process under limits: a loop, an
exit, a crash, a flood of output or a bad reply is an invalid plan with its reason, never a
hang or the end of the run."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse

from mazebot_lab.config.schema import PlannerConfig
from mazebot_lab.errors import InvalidPlanError, PlannerLoadError
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning import bfs, build_adjacency, get_planner, validate_plan
from mazebot_lab.planning.limits import MAX_OUTPUT_BYTES, Limits, run_limited
from mazebot_lab.planning.process import OUTPUT_FILE
from mazebot_lab.planning.protocol import adjacency_from_request, decode_reply, encode_request

ROOT = Path(__file__).resolve().parents[1]
PLANNERS = Path(__file__).parent / "data" / "planners"
MAZE = Maze.empty(3, 2)


def student(tmp_path: Path, source: str, timeout_s: float = 2.0, **kw: object) -> object:
    """Plan corner to corner of MAZE with the routine ``source`` (a file in tmp_path)."""
    (tmp_path / "plan.py").write_text(source)
    cfg = PlannerConfig(name="student", entry="plan.py:plan", timeout_s=timeout_s, **kw)  # type: ignore[arg-type]
    plan = get_planner(cfg, MAZE.width, tmp_path, tmp_path / "run")
    adjacency = build_adjacency(MAZE, cfg.sparse, cfg.max_dense_vertices)
    return plan(adjacency, 0, MAZE.n_cells - 1)


def test_a_student_routine_in_its_process_plans_as_in_the_host(tmp_path: Path) -> None:
    cfg = PlannerConfig(name="student", entry="good.py:plan")
    plan = get_planner(cfg, MAZE.width, PLANNERS, tmp_path)
    assert plan(MAZE.adjacency(), 0, 5) == bfs(MAZE.adjacency(), 0, 5)


def test_a_routine_that_loops_forever_is_stopped_at_its_time_limit(tmp_path: Path) -> None:
    began = time.monotonic()
    with pytest.raises(InvalidPlanError, match=r"'plan.py:plan' took longer than 1 s"):
        student(tmp_path, "def plan(a, s, t):\n    while True:\n        pass\n", timeout_s=1)
    assert time.monotonic() - began < 5


def test_a_routine_that_calls_os_exit_is_an_invalid_plan(tmp_path: Path) -> None:
    source = "import os\ndef plan(a, s, t):\n    os._exit(0)\n"
    with pytest.raises(InvalidPlanError, match=r"exited \(status 0\) without a reply"):
        student(tmp_path, source)


def test_a_routine_that_kills_itself_is_named_by_its_signal(tmp_path: Path) -> None:
    source = "import os, signal\ndef plan(a, s, t):\n    os.kill(os.getpid(), signal.SIGSEGV)\n"
    with pytest.raises(InvalidPlanError, match=r"was killed by SIGSEGV"):
        student(tmp_path, source)


def test_an_exception_names_the_students_file_and_line(tmp_path: Path) -> None:
    source = "def helper(v):\n    return v // 0\n\ndef plan(a, s, t):\n    return [helper(s)]\n"
    with pytest.raises(InvalidPlanError) as caught:
        student(tmp_path, source)
    assert str(caught.value) == (
        "planner raised ZeroDivisionError: integer division or modulo by zero (plan.py line 2)"
    )


def test_a_routine_that_exhausts_its_memory_limit_is_an_invalid_plan(tmp_path: Path) -> None:
    source = "def plan(a, s, t):\n    return [bytearray(2**30)]\n"
    with pytest.raises(InvalidPlanError, match=r"planner raised MemoryError"):
        student(tmp_path, source, memory_limit_mb=512)


def test_what_a_routine_prints_goes_to_a_bounded_file(tmp_path: Path) -> None:
    source = (
        "def plan(a, s, t):\n"
        "    for i in range(40000):\n"
        "        print('step', i, 'x' * 40)\n"
        "    return [0, 1, 2, 5]\n"
    )
    assert student(tmp_path, source) == [0, 1, 2, 5]
    output = (tmp_path / "run" / OUTPUT_FILE).read_bytes()
    assert len(output) == MAX_OUTPUT_BYTES
    assert output.startswith(b"step 0 x")


def test_a_load_error_in_the_child_is_still_bad_input(tmp_path: Path) -> None:
    with pytest.raises(PlannerLoadError, match=r"planner entry 'plan.py:plan': file has no"):
        student(tmp_path, "def route(a, s, t):\n    return []\n")


def test_children_a_planner_leaves_behind_are_killed(tmp_path: Path) -> None:
    script = tmp_path / "leaves_a_child.py"
    script.write_text(
        "import subprocess, sys\n"
        "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'])\n"
        "print('{\"path\": [0]}')\n"
    )
    began = time.monotonic()
    out = run_limited([sys.executable, str(script)], b"", Limits(2.0, None), 100, tmp_path, None)
    # the sleeping child holds the pipes: the call ends at the time limit, not after 60 s
    assert time.monotonic() - began < 5
    assert out.failure == "took longer than 2 s"
    assert out.stdout.strip() == b'{"path": [0]}'


def test_the_cpu_and_memory_limits_are_set_in_the_child(tmp_path: Path) -> None:
    code = "import resource as r; print(r.getrlimit(r.RLIMIT_CPU), r.getrlimit(r.RLIMIT_AS))"
    out = run_limited([sys.executable, "-c", code], b"", Limits(2.5, 300), 1000, tmp_path, None)
    assert out.failure is None
    assert out.stdout.decode().split() == ["(4,", "5)", f"({300 << 20},", f"{300 << 20})"]


def test_a_program_that_cannot_start_is_named(tmp_path: Path) -> None:
    cfg = PlannerConfig(name="process", command="./no_such_program --fast")
    plan = get_planner(cfg, MAZE.width, tmp_path)
    with pytest.raises(InvalidPlanError, match=r"planner './no_such_program' cannot start"):
        plan(MAZE.adjacency(), 0, 5)


# ------------------------------------------------------------------ the protocol


def test_the_request_rebuilds_the_same_matrix_dense_and_sparse() -> None:
    rng = np.random.default_rng(3)
    h, v = Maze.empty(5, 4).h_walls.copy(), Maze.empty(5, 4).v_walls.copy()
    h[1:4, :] = rng.random((3, 5)) < 0.4
    v[:, 1:5] = rng.random((4, 4)) < 0.4
    maze = Maze.empty(5, 4).with_walls(h, v)
    request = json.loads(encode_request(maze.adjacency(), maze.width, 0, 19))
    assert (request["width"], request["height"], request["start"], request["target"]) == (
        5,
        4,
        0,
        19,
    )
    assert json.loads(encode_request(maze.adjacency_sparse(), maze.width, 0, 19)) == request
    dense = adjacency_from_request(request, sparse=False)
    assert isinstance(dense, np.ndarray) and dense.dtype == np.uint8
    assert (dense == maze.adjacency()).all()
    sparse = adjacency_from_request(request, sparse=True)
    assert scipy.sparse.issparse(sparse)
    assert (sparse != maze.adjacency_sparse()).nnz == 0
    assert request["neighbours"][0] == [int(u) for u in np.flatnonzero(maze.adjacency()[0])]


@pytest.mark.parametrize(
    ("reply", "reason"),
    [
        (b"", "wrote no reply"),
        (b"[0, 1]", 'is a JSON list without "path"'),
        (b"path: 0 1", "'path: 0 1' is not JSON"),
        (b"[" * 100000, "is not JSON"),
    ],
)
def test_a_reply_that_is_not_the_protocol_is_an_invalid_plan(reply: bytes, reason: str) -> None:
    with pytest.raises(InvalidPlanError, match=re.escape(reason)):
        decode_reply(reply)


def test_a_reply_with_a_bad_path_fails_validation_with_its_reason() -> None:
    with pytest.raises(InvalidPlanError, match=r"vertex 1 is 'x', not a vertex index"):
        validate_plan(decode_reply(b'{"path": [0, "x"]}'), MAZE, (0, 0), (2, 1))


def c_example(tmp_path: Path) -> str:
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    binary = tmp_path / "protocol_bfs"
    subprocess.run(
        ["gcc", "-O2", "-Wall", "-Werror", "-o", str(binary), str(PLANNERS / "protocol_bfs.c")],
        check=True,
    )
    return str(binary)


@pytest.mark.parametrize("language", ["python", "c"])
@pytest.mark.parametrize("sparse", [False, True])
def test_the_readme_protocol_examples_plan_shortest_paths(
    tmp_path: Path, language: str, sparse: bool
) -> None:
    command = (
        f"{sys.executable} {PLANNERS / 'protocol_bfs.py'}"
        if language == "python"
        else c_example(tmp_path)
    )
    rng = np.random.default_rng(7)
    h, v = Maze.empty(8, 6).h_walls.copy(), Maze.empty(8, 6).v_walls.copy()
    h[1:6, :] = rng.random((5, 8)) < 0.3
    v[:, 1:8] = rng.random((6, 7)) < 0.3
    maze = Maze.empty(8, 6).with_walls(h, v)
    plan = get_planner(PlannerConfig(name="process", command=command), maze.width, tmp_path)
    adjacency = build_adjacency(maze, sparse, 4096)
    for target in (0, 13, 47):
        if maze.distances_from((0, 0))[target // 8, target % 8] < 0:
            continue
        cells = validate_plan(plan(adjacency, 0, target), maze, (0, 0), maze.cell(target))
        assert len(cells) == len(bfs(maze.adjacency(), 0, target))


def readme_planner(tmp_path: Path) -> Path:
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(# my_plan\.py\n.*?)```", text, re.S)
    assert code is not None, "the README's student planner example"
    path = tmp_path / "my_plan.py"
    path.write_text(code.group(1))
    return path


@pytest.mark.parametrize("sparse", [False, True])
def test_the_readme_student_planner_works_dense_and_sparse(tmp_path: Path, sparse: bool) -> None:
    readme_planner(tmp_path)
    maze = Maze.empty(4, 3)
    cfg = PlannerConfig(name="student", entry="my_plan.py:plan", sparse=sparse)
    plan = get_planner(cfg, maze.width, tmp_path, tmp_path)
    cells = validate_plan(plan(build_adjacency(maze, sparse, 4096), 0, 11), maze, (0, 0), (3, 2))
    assert len(cells) == 6
