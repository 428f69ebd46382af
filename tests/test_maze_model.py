"""The maze as the planner sees it (the graph G and its adjacency matrix), its geometry in
the kit, and the shipped lab mazes a teacher builds from it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from composed import compose_run
from conftest import closed_mazes
from hypothesis import given, settings

from mazebot_lab.config.schema import MazeConfig
from mazebot_lab.geometry import CELL_M, Cell
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.model import Maze

LABS = {"lab1": 4, "lab2": 5, "lab3": 6, "lab4": 7, "lab5": 8}  # name -> side in cells


def count_shortest_paths(maze: Maze, a: Cell, b: Cell) -> int:
    """How many distinct shortest paths lead from a to b (0 if b is unreachable)."""
    dist = maze.distances_from(a)
    ways = np.zeros_like(dist)
    ways[a[1], a[0]] = 1
    cells = sorted(
        ((int(dist[y, x]), (x, y)) for y, x in np.argwhere(dist > 0)), key=lambda dc: dc[0]
    )
    for d, (x, y) in cells:
        ways[y, x] = sum(
            ways[n[1], n[0]] for _, n in maze.open_neighbours((x, y)) if dist[n[1], n[0]] == d - 1
        )
    return int(ways[b[1], b[0]])


# --------------------------------------------------------------------------- the graph G


@settings(max_examples=60, deadline=None)
@given(closed_mazes(max_side=12))
def test_adjacency_is_symmetric_0_1_and_joins_cells_with_no_partition(maze: Maze) -> None:
    a = maze.adjacency()
    assert a.shape == (maze.n_cells, maze.n_cells)
    assert set(np.unique(a)) <= {0, 1}
    assert np.array_equal(a, a.T)
    assert not a.diagonal().any()
    for v in range(maze.n_cells):
        neighbours = {maze.vertex(n) for _, n in maze.open_neighbours(maze.cell(v))}
        assert set(np.flatnonzero(a[v])) == neighbours


@settings(max_examples=40, deadline=None)
@given(closed_mazes(max_side=12))
def test_sparse_adjacency_equals_dense(maze: Maze) -> None:
    assert np.array_equal(maze.adjacency_sparse().toarray(), maze.adjacency())


def test_vertex_index_is_y_times_width_plus_x() -> None:
    maze = Maze.empty(5, 3)
    assert maze.vertex((2, 1)) == 7
    assert maze.cell(7) == (2, 1)


@pytest.mark.parametrize(("width", "height"), [(1, 1), (4, 4), (7, 3)])
def test_every_border_once_and_a_post_at_every_corner(width: int, height: int) -> None:
    maze = Maze.empty(width, height)
    borders = maze.borders()
    assert len(borders) == (height + 1) * width + height * (width + 1)
    assert sum(b.wall for b in borders) == 2 * (width + height)  # only the boundary
    assert len({b.midpoint_m for b in borders}) == len(borders)
    posts = maze.posts_m()
    assert len(posts) == (width + 1) * (height + 1)
    assert (0.0, 0.0) in posts
    assert max(posts) == pytest.approx((width * CELL_M, height * CELL_M))


# --------------------------------------------------------------------------- the lab mazes


def lab_config(name: str) -> MazeConfig:
    return compose_run([f"maze={name}"]).maze  # conf/maze/NAME.yaml, as a run composes it


@pytest.mark.parametrize("name", LABS)
def test_lab_maze_is_closed_fully_reachable_with_several_shortest_paths(name: str) -> None:
    cfg = lab_config(name)
    maze = load_maze(cfg, Path("."))  # validates: rectangular and closed
    assert cfg.name == maze.name == name
    assert (maze.width, maze.height) == (LABS[name], LABS[name])
    assert cfg.start is not None and cfg.target is not None and cfg.heading is not None
    start: Cell = (cfg.start[0], cfg.start[1])
    target: Cell = (cfg.target[0], cfg.target[1])
    assert maze.start == start  # the S in the layout
    assert target in maze.goals  # a G in the layout
    assert (maze.distances_from(start) >= 0).all(), "every cell reachable from the start"
    assert not maze.wall(start, cfg.heading), "the robot starts facing an open side"
    assert count_shortest_paths(maze, start, target) >= 2
    # loops: more open borders than a spanning tree has
    assert len(maze.edges()[0]) > maze.n_cells - 1


def test_count_shortest_paths_sees_both_ways_round_a_loop() -> None:
    ring = Maze.empty(2, 2)  # no inner partitions: two ways from one corner to the other
    assert count_shortest_paths(ring, (0, 0), (1, 1)) == 2
    walled = ring.with_walls(ring.h_walls, np.array([[1, 1, 1], [1, 0, 1]], dtype=bool))
    assert count_shortest_paths(walled, (0, 0), (1, 1)) == 1
