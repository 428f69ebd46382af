"""The planner's input: the maze graph as an adjacency matrix, and the planner routine type."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Union

import numpy as np
import numpy.typing as npt

from mazebot_lab.errors import BadInputError
from mazebot_lab.maze.model import Maze

if TYPE_CHECKING:
    import scipy.sparse

# V x V, entry [u, v] = 1 when an edge joins vertices u and v (v = y * width + x).
Adjacency = Union[npt.NDArray[np.uint8], "scipy.sparse.csr_matrix"]

# The paper's routine: plan(adjacency, start vertex, target vertex) -> vertex sequence.
# A student's routine may return anything; validate.validate_plan decides.
PlanFn = Callable[[Adjacency, int, int], object]


def build_adjacency(maze: Maze, sparse: bool, max_dense_vertices: int) -> Adjacency:
    """The maze's adjacency matrix, dense (uint8) or scipy.sparse CSR.

    A dense matrix needs V * V bytes, so beyond ``max_dense_vertices`` cells it is refused
    before anything is allocated.
    """
    if sparse:
        return maze.adjacency_sparse()
    n = maze.n_cells
    if n > max_dense_vertices:
        raise BadInputError(
            f"a dense adjacency matrix for the {maze.width}x{maze.height} maze has {n} cells "
            f"({n * n / 2**20:.0f} MiB), more than planner.max_dense_vertices="
            f"{max_dense_vertices}: set planner.sparse=true"
        )
    return maze.adjacency()
