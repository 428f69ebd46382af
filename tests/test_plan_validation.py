"""A planner's output is checked against the maze; a bad plan is a reason, never a crash."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import overload

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.errors import InvalidPlanError, TaskError
from mazebot_lab.geometry import Cell
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning import (
    Adjacency,
    call_planner,
    check_reachable,
    load_entry,
    validate_plan,
)

PLANNERS = Path(__file__).parent / "data" / "planners"


def corridor_maze() -> Maze:
    """3 x 3 with partitions east of (0, 0) and north of (1, 0): the one shortest way from
    (0, 0) to (2, 0) goes round by y = 1. Vertex numbers, north up:

        6 7 8
        3 4 5
        0|1 2   (and a partition above 1)
    """
    empty = Maze.empty(3, 3)
    h, v = empty.h_walls.copy(), empty.v_walls.copy()
    v[0, 1] = True
    h[1, 1] = True
    return empty.with_walls(h, v)


MAZE = corridor_maze()
START: Cell = (0, 0)
TARGET: Cell = (2, 0)


def run_student(file: str, adjacency: Adjacency | None = None) -> list[Cell]:
    plan = load_entry(f"{file}:plan", PLANNERS)
    matrix = MAZE.adjacency() if adjacency is None else adjacency
    output = call_planner(plan, matrix, MAZE.vertex(START), MAZE.vertex(TARGET))
    return validate_plan(output, MAZE, START, TARGET)


@pytest.mark.parametrize("file", ["good.py", "as_numpy.py"])
def test_a_correct_student_plan_goes_round_the_partition(file: str) -> None:
    assert run_student(file) == [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]
    sparse = run_student(file, MAZE.adjacency_sparse())
    assert sparse == [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]


@pytest.mark.parametrize(
    ("file", "reason"),
    [
        ("wrong_start.py", "starts at (2, 0), expected the start (0, 0)"),
        ("wrong_end.py", "ends at (0, 0), expected the target (2, 0)"),
        ("non_adjacent.py", "step 1: (0, 0) -> (2, 0) is not between adjacent cells"),
        ("through_wall.py", "step 1: (0, 0) -> (1, 0) crosses a partition"),
        ("raises.py", "planner raised ZeroDivisionError: division by zero"),
        ("returns_none.py", "planner returned NoneType None, expected a sequence of vertex"),
        ("returns_garbage.py", "planner returned str 'from 0 go east to 2', expected a sequence"),
        ("returns_floats.py", "vertex 1 is 0.5, not a vertex index"),
        ("changes_maze.py", "planner raised ValueError: assignment destination is read-only"),
    ],
)
@pytest.mark.filterwarnings("ignore::scipy.sparse.SparseEfficiencyWarning")
def test_each_kind_of_bad_student_plan_is_caught_with_its_reason(file: str, reason: str) -> None:
    with pytest.raises(InvalidPlanError) as caught:
        run_student(file)
    assert str(caught.value).startswith(reason)


@pytest.mark.filterwarnings("ignore::scipy.sparse.SparseEfficiencyWarning")
def test_a_routine_that_writes_into_the_matrix_does_not_change_the_maze() -> None:
    dense = MAZE.adjacency()
    sparse = MAZE.adjacency_sparse()
    plan = load_entry("changes_maze.py:plan", PLANNERS)
    for matrix in (dense, sparse):
        with pytest.raises(InvalidPlanError, match="planner raised"):
            call_planner(plan, matrix, 0, 2)
    assert dense[0, 1] == 0
    assert sparse[0, 1] == 0
    assert dense.flags.writeable


def test_a_routine_that_calls_exit_is_an_invalid_plan() -> None:
    def quits(adjacency: Adjacency, start: int, target: int) -> object:
        raise SystemExit("giving up")

    with pytest.raises(InvalidPlanError, match="planner raised SystemExit: giving up"):
        call_planner(quits, MAZE.adjacency(), 0, 2)


def test_a_multi_line_error_is_reported_on_one_line() -> None:
    def noisy(adjacency: Adjacency, start: int, target: int) -> object:
        raise RuntimeError("first line\n  second line")

    with pytest.raises(InvalidPlanError, match=r"^planner raised RuntimeError: first line second"):
        call_planner(noisy, MAZE.adjacency(), 0, 2)


GOOD = [0, 3, 4, 5, 2]


@pytest.mark.parametrize(
    "output",
    [
        GOOD,
        tuple(GOOD),
        np.array(GOOD),
        np.array(GOOD, dtype=np.uint8),
        [np.int64(v) for v in GOOD],
        [float(v) for v in GOOD],  # whole floats: a plan computed in floating point
        np.array(GOOD, dtype=np.float64),
    ],
    ids=["list", "tuple", "int64 array", "uint8 array", "numpy ints", "floats", "float array"],
)
def test_any_sequence_of_whole_vertex_indices_is_a_plan(output: object) -> None:
    assert validate_plan(output, MAZE, START, TARGET) == [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]


@pytest.mark.parametrize(
    ("output", "reason"),
    [
        ([], "the plan is empty"),
        (np.array([], dtype=np.int64), "the plan is empty"),
        ([True, False], "vertex 0 is True, not a vertex index"),
        ([0, 3, "4", 5, 2], "vertex 2 is '4', not a vertex index"),
        ([0, None], "vertex 1 is None, not a vertex index"),
        ([[0, 3], [4, 5]], "vertex 0 is [0, 3], not a vertex index"),
        ([0, float("nan")], "vertex 1 is nan, not a vertex index"),
        (np.array([[0, 3, 4, 5, 2]]), "planner returned a 2-D array of shape (1, 5)"),
        (iter(GOOD), "planner returned list_iterator"),
        ({0, 3, 4, 5, 2}, "planner returned set"),
        (7, "planner returned int 7, expected a sequence"),
        ([0, 3, 9], "vertex 2 is 9, outside 0..8 of the 3x3 maze"),
        ([-1, 0], "vertex 0 is -1, outside 0..8 of the 3x3 maze"),
        ([0, 3, 4, 4, 5, 2], "step 3: (1, 1) -> (1, 1) is not between adjacent cells"),
        ([0, 3, 5, 2], "step 2: (0, 1) -> (2, 1) is not between adjacent cells"),
        ([0, 1, 2], "step 1: (0, 0) -> (1, 0) crosses a partition"),
    ],
)
def test_a_bad_plan_names_its_fault(output: object, reason: str) -> None:
    with pytest.raises(InvalidPlanError) as caught:
        validate_plan(output, MAZE, START, TARGET)
    assert str(caught.value).startswith(reason)


def test_the_row_end_is_not_adjacent_to_the_next_row_start() -> None:
    # vertices 2 and 3 are consecutive numbers but (2, 0) and (0, 1) are far apart
    with pytest.raises(InvalidPlanError, match=r"step 1: \(2, 0\) -> \(0, 1\) is not between"):
        validate_plan([2, 3], MAZE, (2, 0), (0, 1))


def test_a_plan_may_revisit_cells() -> None:
    cells = validate_plan([0, 3, 0, 3, 4, 5, 2], MAZE, START, TARGET)
    assert len(cells) == 7


def test_a_plan_from_a_cell_to_itself_is_that_cell() -> None:
    assert validate_plan([4], MAZE, (1, 1), (1, 1)) == [(1, 1)]


def test_a_walled_off_target_is_refused_before_planning() -> None:
    empty = Maze.empty(3, 3)
    h, v = empty.h_walls.copy(), empty.v_walls.copy()
    v[2, 2] = True  # (2, 2) closed on the west...
    h[2, 2] = True  # ...and on the south
    boxed = empty.with_walls(h, v)
    with pytest.raises(TaskError, match=r"^target \[2, 2\] is unreachable from start \[0, 0\]$"):
        check_reachable(boxed, (0, 0), (2, 2))
    check_reachable(boxed, (0, 0), (1, 2))


def test_a_target_outside_the_maze_is_a_task_error() -> None:
    with pytest.raises(TaskError, match=r"target \[3, 0\] is outside the 3x3 maze"):
        check_reachable(MAZE, (0, 0), (3, 0))


def test_a_sparse_copy_keeps_the_callers_matrix_writable() -> None:
    sparse = scipy.sparse.csr_matrix(MAZE.adjacency())
    call_planner(lambda a, s, t: [s], sparse, 0, 0)
    assert sparse.data.flags.writeable


class Unreadable(Sequence[int]):
    """A home-made sequence that fails when read."""

    def __len__(self) -> int:
        return 3

    @overload
    def __getitem__(self, index: int) -> int: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[int]: ...
    def __getitem__(self, index: int | slice) -> int | Sequence[int]:
        raise KeyError(index)


def test_a_sequence_that_cannot_be_read_is_an_invalid_plan() -> None:
    with pytest.raises(InvalidPlanError, match=r"^reading the plan raised KeyError: 0$"):
        validate_plan(Unreadable(), MAZE, START, TARGET)


anything = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-20, 20)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=3),
    lambda inner: st.lists(inner, max_size=6) | st.tuples(inner, inner),
    max_leaves=12,
)


@given(anything | st.lists(st.integers(-2, 10), max_size=8).map(np.array))
def test_whatever_a_planner_returns_is_a_plan_or_an_invalid_plan(output: object) -> None:
    try:
        cells = validate_plan(output, MAZE, START, TARGET)
    except InvalidPlanError:
        return
    assert cells[0] == START
    assert cells[-1] == TARGET
