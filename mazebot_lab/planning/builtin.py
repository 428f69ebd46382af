"""Built-in planners with the paper's interface: plan(adjacency, start, target) -> vertices.

Each accepts a dense array or a scipy.sparse matrix. Every nonzero entry is an edge of weight
1, as in the paper's graph (w = 1 for every edge), so each returns a path of fewest steps.
An unreachable target gives an empty list.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse
from scipy.sparse import csgraph

from mazebot_lab.planning.adjacency import Adjacency

Predecessors = npt.NDArray[np.int32]


def _graph(adjacency: Adjacency, start: int, target: int) -> Any:
    """A CSR copy of the matrix with unit weights and no explicit zeros (csgraph takes those
    for edges)."""
    graph = scipy.sparse.csr_matrix(adjacency, copy=True, dtype=np.float64)
    graph.eliminate_zeros()
    graph.data[:] = 1.0
    rows, cols = graph.shape
    if rows != cols:
        raise ValueError(f"adjacency matrix is {rows}x{cols}, not square")
    for what, vertex in (("start", start), ("target", target)):
        if not 0 <= vertex < rows:
            raise ValueError(f"{what} vertex {vertex} is outside 0..{rows - 1}")
    return graph


def _walk_back(predecessors: Predecessors, start: int, target: int) -> list[int]:
    """Follow csgraph's predecessor array (-9999 = none) from target back to start."""
    if target != start and predecessors[target] < 0:
        return []
    path = [target]
    while path[-1] != start:
        path.append(int(predecessors[path[-1]]))
    path.reverse()
    return path


def bfs(adjacency: Adjacency, start: int, target: int) -> list[int]:
    """Breadth-first search (every vertex reachable from start is visited)."""
    graph = _graph(adjacency, start, target)
    _, predecessors = csgraph.breadth_first_order(
        graph, start, directed=True, return_predecessors=True
    )
    return _walk_back(predecessors, start, target)


def dijkstra(adjacency: Adjacency, start: int, target: int) -> list[int]:
    """Dijkstra's algorithm (unit weights)."""
    graph = _graph(adjacency, start, target)
    _, predecessors = csgraph.dijkstra(
        graph, directed=True, indices=start, return_predecessors=True
    )
    return _walk_back(predecessors, start, target)


def make_astar(width: int) -> Callable[[Adjacency, int, int], list[int]]:
    """A* with the Manhattan heuristic for a maze ``width`` cells wide (v = y * width + x)."""
    if width < 1:
        raise ValueError(f"maze width {width} must be at least 1")

    def astar(adjacency: Adjacency, start: int, target: int) -> list[int]:
        graph = _graph(adjacency, start, target)
        n = graph.shape[0]
        # Plain lists: indexing them is several times faster than numpy scalars in this loop.
        indptr: list[int] = graph.indptr.tolist()
        indices: list[int] = graph.indices.tolist()
        vertices = np.arange(n)
        h: list[int] = (
            np.abs(vertices % width - target % width) + np.abs(vertices // width - target // width)
        ).tolist()
        # A heap key packs (f, -g, v) into one int (ints compare faster than tuples); among
        # equal f the deepest vertex comes first, so fewer ties are explored.
        bits = n.bit_length()  # g and v are below 2**bits
        field = (1 << bits) - 1
        g = [n] * n  # n steps: more than any path
        parent = [-1] * n
        g[start] = 0
        push, pop = heapq.heappush, heapq.heappop
        frontier = [(h[start] << 2 * bits) | (field << bits) | start]
        while frontier:
            key = pop(frontier)
            u = key & field
            if u == target:
                break
            g_u = field - ((key >> bits) & field)
            if g_u > g[u]:
                continue  # a stale entry: u was reached in fewer steps since
            g_v = g_u + 1
            for k in range(indptr[u], indptr[u + 1]):
                v = indices[k]
                if g_v < g[v]:
                    g[v] = g_v
                    parent[v] = u
                    push(frontier, ((g_v + h[v]) << 2 * bits) | ((field - g_v) << bits) | v)
        if g[target] == n:
            return []
        path = [target]
        while path[-1] != start:
            path.append(parent[path[-1]])
        path.reverse()
        return path

    return astar
