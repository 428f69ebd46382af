"""Planners with the paper's interface: plan(adjacency, start vertex, target vertex)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given, settings
from hypothesis import strategies as st

from mazebot_lab.config.schema import PlannerConfig
from mazebot_lab.errors import BadInputError, ConfigError, PlannerLoadError
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning import (
    Adjacency,
    bfs,
    build_adjacency,
    dijkstra,
    get_planner,
    load_entry,
    make_astar,
    validate_plan,
)

PLANNERS = Path(__file__).parent / "data" / "planners"
Planner = Callable[[Adjacency, int, int], list[int]]


def random_maze(width: int, height: int, wall_fraction: float, rng: np.random.Generator) -> Maze:
    """A closed maze with each inner border a partition with probability ``wall_fraction``."""
    empty = Maze.empty(width, height)
    h, v = empty.h_walls.copy(), empty.v_walls.copy()
    h[1:height, :] = rng.random((height - 1, width)) < wall_fraction
    v[:, 1:width] = rng.random((height, width - 1)) < wall_fraction
    return empty.with_walls(h, v)


def builtins(width: int) -> dict[str, Planner]:
    return {"bfs": bfs, "dijkstra": dijkstra, "astar": make_astar(width)}


# ------------------------------------------------------------------ adjacency


def test_the_dense_matrix_is_v_by_v_zeros_and_ones() -> None:
    maze = random_maze(4, 3, 0.3, np.random.default_rng(1))
    dense = build_adjacency(maze, sparse=False, max_dense_vertices=4096)
    assert isinstance(dense, np.ndarray)
    assert dense.shape == (12, 12)
    assert dense.dtype == np.uint8
    sparse = build_adjacency(maze, sparse=True, max_dense_vertices=4096)
    assert scipy.sparse.issparse(sparse)
    assert not isinstance(sparse, np.ndarray)
    assert (sparse.toarray() == dense).all()


def test_a_dense_matrix_beyond_the_limit_is_refused_before_allocating(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def must_not_allocate(self: Maze) -> None:
        raise AssertionError("the dense matrix was built")

    monkeypatch.setattr(Maze, "adjacency", must_not_allocate)
    maze = Maze.empty(65, 64)
    with pytest.raises(BadInputError) as caught:
        build_adjacency(maze, sparse=False, max_dense_vertices=4096)
    message = str(caught.value)
    assert "65x64" in message
    assert "4160 cells" in message
    assert "planner.max_dense_vertices=4096" in message
    assert message.endswith("set planner.sparse=true")
    assert scipy.sparse.issparse(build_adjacency(maze, sparse=True, max_dense_vertices=4096))


# ------------------------------------------------------------------ built-in planners


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_in_an_empty_maze_the_path_is_as_long_as_the_manhattan_distance(name: str) -> None:
    maze = Maze.empty(5, 4)
    plan = builtins(5)[name]
    for adjacency in (maze.adjacency(), maze.adjacency_sparse()):
        path = plan(adjacency, maze.vertex((0, 0)), maze.vertex((4, 3)))
        cells = validate_plan(path, maze, (0, 0), (4, 3))
        assert len(cells) - 1 == 7


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_a_planner_returns_plain_int_vertices(name: str) -> None:
    maze = Maze.empty(3, 3)
    path = builtins(3)[name](maze.adjacency_sparse(), 0, 8)
    assert all(type(v) is int for v in path)


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_an_unreachable_target_gives_an_empty_plan(name: str) -> None:
    empty = Maze.empty(3, 1)
    v = empty.v_walls.copy()
    v[0, 2] = True  # (2, 0) cut off from (1, 0)
    maze = empty.with_walls(empty.h_walls.copy(), v)
    assert builtins(3)[name](maze.adjacency(), 0, 2) == []
    assert builtins(3)[name](maze.adjacency(), 0, 1) == [0, 1]


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_a_plan_from_a_cell_to_itself_is_that_cell(name: str) -> None:
    assert builtins(2)[name](Maze.empty(2, 2).adjacency(), 3, 3) == [3]


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_other_matrix_forms_are_accepted(name: str) -> None:
    """A student's own test may hand over a bool array, a csr_array or explicit zeros."""
    maze = Maze.empty(3, 3)
    dense = maze.adjacency()
    rows, cols = np.nonzero(dense)
    with_zeros = scipy.sparse.csr_matrix(  # a stored zero between (0, 0) and (1, 1): no edge
        (np.append(dense[rows, cols], 0), (np.append(rows, 0), np.append(cols, 4))), shape=(9, 9)
    )
    assert with_zeros.nnz == dense.sum() + 1
    for adjacency in (dense.astype(bool), scipy.sparse.csr_array(dense), with_zeros):
        path = builtins(3)[name](adjacency, 0, 8)
        assert len(validate_plan(path, maze, (0, 0), (2, 2))) == 5


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_bad_planner_arguments_are_named(name: str) -> None:
    plan = builtins(3)[name]
    with pytest.raises(ValueError, match=r"target vertex 9 is outside 0\.\.8"):
        plan(Maze.empty(3, 3).adjacency(), 0, 9)
    with pytest.raises(ValueError, match="adjacency matrix is 3x4, not square"):
        plan(np.zeros((3, 4), dtype=np.uint8), 0, 1)


def test_astar_needs_a_positive_width() -> None:
    with pytest.raises(ValueError, match="maze width 0"):
        make_astar(0)


mazes = st.builds(
    lambda w, h, p, seed: random_maze(w, h, p, np.random.default_rng(seed)),
    st.integers(1, 9),
    st.integers(1, 9),
    st.sampled_from([0.0, 0.2, 0.4, 0.6]),
    st.integers(0, 2**32 - 1),
)


@settings(max_examples=60, deadline=None)
@given(maze=mazes, data=st.data())
def test_every_builtin_planner_finds_a_valid_shortest_path(maze: Maze, data: st.DataObject) -> None:
    cell = st.tuples(st.integers(0, maze.width - 1), st.integers(0, maze.height - 1))
    start, target = data.draw(cell), data.draw(cell)
    distance = int(maze.distances_from(start)[target[1], target[0]])
    lengths = set()
    for name, plan in builtins(maze.width).items():
        for adjacency in (maze.adjacency(), maze.adjacency_sparse()):
            path = plan(adjacency, maze.vertex(start), maze.vertex(target))
            if distance < 0:
                assert path == [], name
                continue
            cells = validate_plan(path, maze, start, target)
            assert len(cells) - 1 == distance, name
            lengths.add(len(cells))
    assert len(lengths) <= 1


# ------------------------------------------------------------------ student routines


def test_a_student_file_is_loaded_by_path_relative_to_the_base_dir() -> None:
    plan = load_entry("good.py:plan", PLANNERS)
    assert plan(Maze.empty(2, 1).adjacency(), 0, 1) == [0, 1]
    absolute = load_entry(f"{PLANNERS / 'good.py'}:plan", Path("/nonexistent"))
    assert absolute(Maze.empty(2, 1).adjacency(), 1, 0) == [1, 0]


def test_two_loads_of_one_file_are_separate_modules() -> None:
    first = load_entry("good.py:plan", PLANNERS)
    second = load_entry("good.py:plan", PLANNERS)
    assert first is not second
    assert first.__module__ != second.__module__


def test_a_routine_is_loaded_from_an_importable_module() -> None:
    assert load_entry("mazebot_lab.planning.builtin:bfs", PLANNERS) is bfs


@pytest.mark.parametrize(
    ("entry", "what"),
    [
        ("good.py", "expected PATH.py:function or module:function"),
        ("good.py:", "expected PATH.py:function or module:function"),
        ("good.py:not-a-name", "'not-a-name' is not a function name"),
        ("missing.py:plan", "file {dir}/missing.py not found"),
        ("misnamed.py:plan", "file has no function 'plan' (did you mean 'plan_path'?)"),
        ("good.py:route", "file has no function 'route'"),
        ("not_callable.py:plan", "'plan' is a list, not a function"),
        (
            "wrong_signature.py:plan",
            "plan(adjacency) cannot be called as plan(adjacency, start, target)",
        ),
        (
            "import_error.py:plan",
            "importing import_error.py raised ModuleNotFoundError: "
            "No module named 'mazebot_no_such_package'",
        ),
        ("mazebot_no_such_package.planner:plan", "no module named 'mazebot_no_such_package'"),
        ("mazebot_lab.planning.builtin:plan", "module has no function 'plan'"),
        ("good:plan", "no module named 'good' (for the file, write good.py:plan)"),
        ("not a module:plan", "'not a module' is neither a PATH.py file nor a module name"),
        ("notes.txt/x:plan", "file {dir}/notes.txt/x not found"),
    ],
)
def test_a_load_error_is_one_line_naming_the_entry(entry: str, what: str) -> None:
    with pytest.raises(PlannerLoadError) as caught:
        load_entry(entry, PLANNERS)
    assert str(caught.value) == f"planner entry {entry!r}: {what.format(dir=PLANNERS)}"


def test_a_syntax_error_names_the_file_and_line(tmp_path: Path) -> None:
    (tmp_path / "broken.py").write_text("def plan(adjacency, start, target)\n    return [start]\n")
    with pytest.raises(PlannerLoadError) as caught:
        load_entry("broken.py:plan", tmp_path)
    assert str(caught.value) == (
        "planner entry 'broken.py:plan': syntax error in broken.py line 1: expected ':'"
    )


def test_a_file_that_is_not_python_is_refused(tmp_path: Path) -> None:
    (tmp_path / "plan.txt").write_text("plan = 1\n")
    with pytest.raises(PlannerLoadError, match=r"plan.txt is not a Python file"):
        load_entry("./plan.txt:plan", tmp_path)


# ------------------------------------------------------------------ selection


@pytest.mark.parametrize("name", ["bfs", "dijkstra", "astar"])
def test_the_config_picks_a_builtin_planner(name: str) -> None:
    maze = Maze.empty(4, 2)
    plan = get_planner(PlannerConfig(name=name), maze.width, PLANNERS)
    assert len(validate_plan(plan(maze.adjacency(), 0, 7), maze, (0, 0), (3, 1))) == 5


def test_the_config_picks_a_student_routine() -> None:
    plan = get_planner(PlannerConfig(name="student", entry="good.py:plan"), 2, PLANNERS)
    assert plan(Maze.empty(2, 1).adjacency(), 0, 1) == [0, 1]


def test_a_student_planner_needs_an_entry() -> None:
    with pytest.raises(ConfigError, match=r"planner=student needs planner\.entry="):
        get_planner(PlannerConfig(name="student"), 2, PLANNERS)


def test_an_unknown_planner_is_named_with_a_suggestion() -> None:
    with pytest.raises(ConfigError) as caught:
        get_planner(PlannerConfig(name="a-star"), 2, PLANNERS)
    assert str(caught.value) == (
        "unknown planner 'a-star': expected one of bfs, dijkstra, astar, student, process "
        "(did you mean 'astar'?)"
    )


def test_a_module_entry_that_fails_to_import_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "course_broken.py").write_text("def plan(adjacency, start, target) return []\n")
    (tmp_path / "course_raising.py").write_text("raise RuntimeError('no\\nmaze here')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(PlannerLoadError) as caught:
        load_entry("course_broken:plan", tmp_path)
    assert str(caught.value).startswith(
        "planner entry 'course_broken:plan': syntax error in course_broken.py line 1:"
    )
    with pytest.raises(PlannerLoadError) as caught:
        load_entry("course_raising:plan", tmp_path)
    assert str(caught.value) == (
        "planner entry 'course_raising:plan': importing course_raising raised "
        "RuntimeError: no maze here"
    )
