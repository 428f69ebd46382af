"""Table 1: a vertex path becomes one action code per cell, and back."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.geometry import Cell, Heading, step
from mazebot_lab.planning.actions import (
    actions_to_cells,
    heading_after,
    heading_towards,
    path_to_actions,
)
from mazebot_lab.robot.actions import Action


def test_table_1_codes_and_angles() -> None:
    assert [int(a) for a in Action] == [0, 1, 2, 3, 4]
    assert [a.theta_r_rad for a in Action] == [0.0, -math.pi / 2, math.pi / 2, math.pi, 0.0]


def test_the_paper_turns_left_by_minus_a_quarter_turn_so_thetar_is_clockwise() -> None:
    assert Action.LEFT.theta_r_rad == -math.pi / 2
    assert Heading.N.turned(Action.LEFT.quarter_turns_clockwise) is Heading.W
    assert Heading.N.turned(Action.RIGHT.quarter_turns_clockwise) is Heading.E


@pytest.mark.parametrize(
    ("first_step", "code"),
    [((0, 1), Action.KEEP), ((-1, 0), Action.LEFT), ((1, 0), Action.RIGHT), ((0, -1), Action.BACK)],
)
def test_a_robot_facing_north_turns_to_face_the_next_cell(
    first_step: tuple[int, int], code: Action
) -> None:
    start = (5, 5)
    nxt = (start[0] + first_step[0], start[1] + first_step[1])
    assert path_to_actions([start, nxt], Heading.N) == [int(code), 4]


def test_a_robot_facing_north_whose_path_goes_east_first_turns_right() -> None:
    assert path_to_actions([(0, 0), (1, 0), (2, 0)], Heading.N) == [2, 0, 4]


def test_later_turns_are_relative_to_the_heading_the_robot_arrives_with() -> None:
    # east, east, north, west, west, south: right-keep-left-left-keep-left-stop
    path = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1), (0, 0)]
    assert path_to_actions(path, Heading.E) == [0, 0, 1, 1, 0, 1, 4]
    assert path_to_actions(path, Heading.S) == [1, 0, 1, 1, 0, 1, 4]


def test_the_action_sequence_is_as_long_as_the_path_and_ends_with_stop() -> None:
    path = [(0, 0), (0, 1), (1, 1), (1, 2), (1, 3)]
    actions = path_to_actions(path, Heading.W)
    assert len(actions) == len(path)
    assert actions[-1] == Action.STOP
    assert Action.STOP not in actions[:-1]


def test_a_path_of_one_cell_is_a_single_stop() -> None:
    assert path_to_actions([(3, 2)], Heading.S) == [4]


def test_codes_are_plain_ints() -> None:
    assert all(type(code) is int for code in path_to_actions([(0, 0), (1, 0)], Heading.N))


def test_cells_that_are_not_adjacent_are_rejected_by_name() -> None:
    with pytest.raises(ValueError, match=r"path cells 1 and 2, \(1, 0\) and \(3, 0\), are not"):
        path_to_actions([(0, 0), (1, 0), (3, 0)], Heading.N)
    with pytest.raises(ValueError, match="not adjacent"):
        path_to_actions([(0, 0), (0, 0)], Heading.N)


def test_an_empty_path_has_no_actions() -> None:
    with pytest.raises(ValueError, match="empty path"):
        path_to_actions([], Heading.N)


def test_the_robot_stops_at_the_first_stop() -> None:
    assert actions_to_cells([0, 4, 2, 0], (0, 0), Heading.N) == [(0, 0), (0, 1)]
    assert heading_after([2, 4, 1], Heading.N) is Heading.E


def test_when_the_actions_run_out_the_robot_stays_in_the_cell_it_entered() -> None:
    assert actions_to_cells([0, 0], (0, 0), Heading.E) == [(0, 0), (1, 0), (2, 0)]
    assert actions_to_cells([], (4, 4), Heading.E) == [(4, 4)]


def test_turn_back_reverses_the_heading() -> None:
    assert actions_to_cells([3, 4], (2, 2), Heading.N) == [(2, 2), (2, 1)]
    assert heading_after([3, 4], Heading.N) is Heading.S


def test_a_code_outside_table_1_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"action 1 is 7, not a Table 1 code"):
        actions_to_cells([0, 7], (0, 0), Heading.N)


def test_heading_towards() -> None:
    assert heading_towards((1, 1), (1, 2)) is Heading.N
    assert heading_towards((1, 1), (0, 1)) is Heading.W
    assert heading_towards((1, 1), (2, 2)) is None


walks = st.tuples(
    st.tuples(st.integers(-20, 20), st.integers(-20, 20)),
    st.sampled_from(Heading),
    st.lists(st.sampled_from(Heading), max_size=40),
)


@given(walks)
def test_a_random_walk_survives_the_round_trip_through_action_codes(
    walk: tuple[Cell, Heading, list[Heading]],
) -> None:
    start, heading, moves = walk
    cells = [start]
    for move in moves:
        cells.append(step(cells[-1], move))
    actions = path_to_actions(cells, heading)
    assert len(actions) == len(cells)
    assert actions_to_cells(actions, start, heading) == cells
    assert heading_after(actions, heading) is (moves[-1] if moves else heading)
