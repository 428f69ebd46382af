"""Planning on a 512 x 512 maze with sparse adjacency (DESIGN section 6: well under a second).

Prints the figures and writes them to benchmarks/results/planning.json.
Usage: python benchmarks/bench_planning.py [--size 512] [--seed 0] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TypeVar

import numpy as np
import scipy.sparse
from scipy.sparse import csgraph

from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import Heading
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning import (
    Adjacency,
    bfs,
    build_adjacency,
    call_planner,
    check_reachable,
    dijkstra,
    make_astar,
    path_to_actions,
    validate_plan,
)

RESULTS = Path(__file__).parent / "results" / "planning.json"
T = TypeVar("T")


def connected_maze(size: int, extra_openings: float, rng: np.random.Generator) -> Maze:
    """A random spanning tree of the grid (Kruskal on random weights) plus extra openings.

    The tree keeps every cell reachable; the extra openings add loops, so shortest paths
    are not unique and A* has real choices to make.
    """
    grid = Maze.empty(size, size, name=f"random{size}")
    u, v = grid.edges()  # every inner border of the empty maze
    weights = rng.random(len(u)) + 1.0  # strictly positive: csgraph drops zero weights
    n = grid.n_cells
    tree = csgraph.minimum_spanning_tree(scipy.sparse.csr_matrix((weights, (u, v)), shape=(n, n)))
    tree_u, tree_v = (i.astype(np.int64) for i in tree.nonzero())  # n * n overflows int32
    keys = np.minimum(tree_u, tree_v) * n + np.maximum(tree_u, tree_v)
    is_open = np.isin(u * n + v, keys) | (rng.random(len(u)) < extra_openings)
    h = grid.h_walls.copy()
    w = grid.v_walls.copy()
    east = v == u + 1  # the edge list holds east neighbours, then north ones
    ue, un = u[east], u[~east]
    w[ue // size, ue % size + 1] = ~is_open[east]
    h[un // size + 1, un % size] = ~is_open[~east]
    return grid.with_walls(h, w)


def planners_for(width: int) -> dict[str, Callable[[Adjacency, int, int], list[int]]]:
    return {"bfs": bfs, "dijkstra": dijkstra, "astar": make_astar(width)}


def best_of(repeats: int, fn: Callable[[], T]) -> tuple[float, T]:
    """The fastest of ``repeats`` runs in seconds, and the last result."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--extra-openings", type=float, default=0.05)
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    t_maze, maze = best_of(1, lambda: connected_maze(args.size, args.extra_openings, rng))
    start, target = (0, 0), (args.size - 1, args.size - 1)
    s, t = maze.vertex(start), maze.vertex(target)
    figures: dict[str, float | int | str] = {
        "size": f"{args.size}x{args.size}",
        "vertices": maze.n_cells,
        "maze_build_s": t_maze,
    }
    figures["adjacency_sparse_s"], adjacency = best_of(
        args.repeats, lambda: build_adjacency(maze, sparse=True, max_dense_vertices=4096)
    )
    t0 = time.perf_counter()
    try:
        build_adjacency(maze, sparse=False, max_dense_vertices=4096)
        raise SystemExit("a dense matrix for this maze was not refused")
    except BadInputError:
        figures["dense_refusal_s"] = time.perf_counter() - t0

    lengths = {}
    for name, plan in planners_for(maze.width).items():
        figures[f"{name}_s"], path = best_of(args.repeats, partial(plan, adjacency, s, t))
        lengths[name] = len(path) - 1
    if len(set(lengths.values())) != 1:
        raise SystemExit(f"planners disagree on the path length: {lengths}")
    figures["path_steps"] = lengths["bfs"]
    path = bfs(adjacency, s, t)
    figures["validate_plan_s"], cells = best_of(
        args.repeats, lambda: validate_plan(path, maze, start, target)
    )
    figures["path_to_actions_s"], _ = best_of(
        args.repeats, lambda: path_to_actions(cells, Heading.N)
    )
    figures["check_reachable_s"], _ = best_of(1, lambda: check_reachable(maze, start, target))

    def as_the_runner_does() -> list[int]:
        """Reachability, adjacency, A* through call_planner, validation, Table 1 codes."""
        check_reachable(maze, start, target)
        given = build_adjacency(maze, sparse=True, max_dense_vertices=4096)
        output = call_planner(make_astar(maze.width), given, s, t)
        return path_to_actions(validate_plan(output, maze, start, target), Heading.N)

    figures["runner_sequence_astar_s"], _ = best_of(1, as_the_runner_does)

    # The default config plans on a dense matrix up to 4096 cells: the largest such maze.
    small = connected_maze(64, args.extra_openings, rng)
    dense = build_adjacency(small, sparse=False, max_dense_vertices=4096)
    for name, plan in planners_for(small.width).items():
        figures[f"dense_64x64_{name}_s"], _ = best_of(
            args.repeats, partial(call_planner, plan, dense, 0, small.n_cells - 1)
        )

    width = max(len(k) for k in figures)
    for key, value in figures.items():
        shown = f"{value * 1e3:10.1f} ms" if isinstance(value, float) else f"{value:>10}"
        print(f"{key:<{width}}  {shown}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"written to {RESULTS}")


if __name__ == "__main__":
    main()
