"""The maze: a rectangular grid of cells with partitions on some cell borders.

Walls are stored once per border, so a wall is always seen the same from both sides:
``h_walls[j, x]`` is the horizontal border at y = j under cell (x, j) (j = 0 is the south
boundary, j = height the north one); ``v_walls[y, i]`` is the vertical border at x = i
left of cell (i, y) (i = 0 is the west boundary, i = width the east one).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mazebot_lab.errors import MazeValidationError, TaskError
from mazebot_lab.geometry import CELL_M, Cell, Heading, step

if TYPE_CHECKING:
    import scipy.sparse

BoolGrid = npt.NDArray[np.bool_]

# Per-cell wall bits, as in the .num and .maz formats.
WALL_BITS = {Heading.N: 1, Heading.E: 2, Heading.S: 4, Heading.W: 8}


@dataclass(frozen=True)
class Border:
    """A border between two adjacent cells (or a cell and the outside), in the maze frame."""

    cell: Cell
    heading: Heading  # the side of ``cell`` this border is on
    midpoint_m: tuple[float, float]
    horizontal: bool  # True: runs east-west (a north or south side)
    wall: bool


@dataclass(frozen=True, eq=False)
class Maze:
    width: int
    height: int
    h_walls: BoolGrid
    v_walls: BoolGrid
    name: str = "unnamed"
    start: Cell | None = None
    goals: tuple[Cell, ...] = field(default_factory=tuple)
    # Breadth-first distances already computed, by start cell (a maze does not change).
    _distances: dict[Cell, npt.NDArray[np.int64]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise MazeValidationError(f"maze size {self.width}x{self.height} has no cells")
        if self.h_walls.shape != (self.height + 1, self.width):
            raise ValueError(
                f"h_walls shape {self.h_walls.shape} != {(self.height + 1, self.width)}"
            )
        if self.v_walls.shape != (self.height, self.width + 1):
            raise ValueError(
                f"v_walls shape {self.v_walls.shape} != {(self.height, self.width + 1)}"
            )
        self.h_walls.setflags(write=False)
        self.v_walls.setflags(write=False)

    # ------------------------------------------------------------------ construction

    @classmethod
    def empty(cls, width: int, height: int, name: str = "unnamed") -> Maze:
        """A closed maze with no inner partitions."""
        h = np.zeros((height + 1, width), dtype=bool)
        v = np.zeros((height, width + 1), dtype=bool)
        h[0, :] = h[height, :] = True
        v[:, 0] = v[:, width] = True
        return cls(width, height, h, v, name=name)

    @classmethod
    def from_cell_walls(
        cls,
        bits: npt.NDArray[np.integer],
        name: str = "unnamed",
        start: Cell | None = None,
        goals: tuple[Cell, ...] = (),
    ) -> Maze:
        """Build from per-cell wall bits ``bits[y, x]`` (N=1, E=2, S=4, W=8).

        Each inner border is described by both of its cells; they must agree.
        """
        height, width = bits.shape
        b = bits.astype(np.int64)
        north = (b & 1) != 0
        east = (b & 2) != 0
        south = (b & 4) != 0
        west = (b & 8) != 0
        # inner horizontal borders: cell (x, y) north vs cell (x, y + 1) south
        bad = np.argwhere(north[:-1, :] != south[1:, :])
        if len(bad):
            y, x = (int(v) for v in bad[0])
            raise MazeValidationError(
                f"one-sided wall: cell ({x}, {y}) says north is "
                f"{'closed' if north[y, x] else 'open'} but cell ({x}, {y + 1}) says south is "
                f"{'closed' if south[y + 1, x] else 'open'}"
            )
        bad = np.argwhere(east[:, :-1] != west[:, 1:])
        if len(bad):
            y, x = (int(v) for v in bad[0])
            raise MazeValidationError(
                f"one-sided wall: cell ({x}, {y}) says east is "
                f"{'closed' if east[y, x] else 'open'} but cell ({x + 1}, {y}) says west is "
                f"{'closed' if west[y, x + 1] else 'open'}"
            )
        h = np.zeros((height + 1, width), dtype=bool)
        v = np.zeros((height, width + 1), dtype=bool)
        h[:height, :] = south
        h[height, :] = north[height - 1, :]
        v[:, :width] = west
        v[:, width] = east[:, width - 1]
        return cls(width, height, h, v, name=name, start=start, goals=tuple(goals))

    def cell_walls(self) -> npt.NDArray[np.uint8]:
        """Per-cell wall bits ``[y, x]`` (N=1, E=2, S=4, W=8)."""
        bits = (
            self.h_walls[1:, :] * 1
            + self.v_walls[:, 1:] * 2
            + self.h_walls[:-1, :] * 4
            + self.v_walls[:, :-1] * 8
        )
        return np.asarray(bits, dtype=np.uint8)

    def with_walls(self, h_walls: BoolGrid, v_walls: BoolGrid) -> Maze:
        return Maze(self.width, self.height, h_walls, v_walls, self.name, self.start, self.goals)

    # ------------------------------------------------------------------ queries

    @property
    def n_cells(self) -> int:
        return self.width * self.height

    def contains(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.width and 0 <= cell[1] < self.height

    def vertex(self, cell: Cell) -> int:
        return cell[1] * self.width + cell[0]

    def cell(self, vertex: int) -> Cell:
        return (vertex % self.width, vertex // self.width)

    def wall(self, cell: Cell, heading: Heading) -> bool:
        """Is there a partition on this side of the cell?"""
        x, y = cell
        if heading is Heading.N:
            return bool(self.h_walls[y + 1, x])
        if heading is Heading.S:
            return bool(self.h_walls[y, x])
        if heading is Heading.E:
            return bool(self.v_walls[y, x + 1])
        return bool(self.v_walls[y, x])

    def open_neighbours(self, cell: Cell) -> list[tuple[Heading, Cell]]:
        return [(h, step(cell, h)) for h in Heading if not self.wall(cell, h)]

    def check_cell(self, cell: Cell, what: str) -> None:
        if not self.contains(cell):
            raise TaskError(
                f"{what} {list(cell)} is outside the {self.width}x{self.height} maze "
                f"(x in 0..{self.width - 1}, y in 0..{self.height - 1})"
            )

    # ------------------------------------------------------------------ validation

    def validate(self) -> None:
        """The kit's rules: rectangular (by construction) and closed to the outside world."""
        checks = (
            (self.h_walls[0, :], lambda i: ((i, 0), "south")),
            (self.h_walls[self.height, :], lambda i: ((i, self.height - 1), "north")),
            (self.v_walls[:, 0], lambda i: ((0, i), "west")),
            (self.v_walls[:, self.width], lambda i: ((self.width - 1, i), "east")),
        )
        for line, where in checks:
            gaps = np.flatnonzero(~line)
            if len(gaps):
                cell, side = where(int(gaps[0]))
                raise MazeValidationError(
                    f"maze {self.name!r} is not closed: the {side} side of cell "
                    f"({cell[0]}, {cell[1]}) is open to the outside"
                )

    # ------------------------------------------------------------------ graph

    def edges(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Every open inner border as a pair of vertex arrays (u, v), each edge once."""
        w = self.width
        ys, xs = np.nonzero(~self.v_walls[:, 1:w])  # between (x, y) and (x + 1, y)
        u_e = ys * w + xs
        ys2, xs2 = np.nonzero(~self.h_walls[1 : self.height, :])  # between (x, y) and (x, y+1)
        u_n = ys2 * w + xs2
        u = np.concatenate([u_e, u_n]).astype(np.int64)
        v = np.concatenate([u_e + 1, u_n + w]).astype(np.int64)
        return u, v

    def adjacency(self) -> npt.NDArray[np.uint8]:
        """The V x V 0/1 adjacency matrix the planner receives (dense)."""
        n = self.n_cells
        a = np.zeros((n, n), dtype=np.uint8)
        u, v = self.edges()
        a[u, v] = 1
        a[v, u] = 1
        return a

    def adjacency_sparse(self) -> scipy.sparse.csr_matrix:
        """The same matrix as a scipy.sparse CSR matrix (for large mazes)."""
        import scipy.sparse

        n = self.n_cells
        u, v = self.edges()
        data = np.ones(2 * len(u), dtype=np.uint8)
        return scipy.sparse.csr_matrix(
            (data, (np.concatenate([u, v]), np.concatenate([v, u]))), shape=(n, n)
        )

    def distances_from(self, cell: Cell) -> npt.NDArray[np.int64]:
        """Breadth-first distances (in cells) from ``cell`` to every cell, -1 if unreachable
        (read-only; computed once per start cell)."""
        known = self._distances.get(cell)
        if known is not None:
            return known
        from scipy.sparse import csgraph

        d = csgraph.shortest_path(
            self.adjacency_sparse(), unweighted=True, indices=self.vertex(cell)
        )
        out = np.where(np.isinf(d), -1, d).astype(np.int64).reshape(self.height, self.width)
        out.setflags(write=False)
        self._distances[(cell[0], cell[1])] = out
        return out

    def shortest_path_length(self, a: Cell, b: Cell) -> int | None:
        """Number of steps of a shortest path from a to b, or None if b is unreachable."""
        d = int(self.distances_from(a)[b[1], b[0]])
        return None if d < 0 else d

    # ------------------------------------------------------------------ geometry (metres)

    def borders(self) -> list[Border]:
        """Every cell border, inner and outer, once each."""
        out: list[Border] = []
        for j in range(self.height + 1):
            for x in range(self.width):
                cell, side = ((x, j), Heading.S) if j < self.height else ((x, j - 1), Heading.N)
                out.append(
                    Border(
                        cell, side, ((x + 0.5) * CELL_M, j * CELL_M), True, bool(self.h_walls[j, x])
                    )
                )
        for y in range(self.height):
            for i in range(self.width + 1):
                cell, side = ((i, y), Heading.W) if i < self.width else ((i - 1, y), Heading.E)
                out.append(
                    Border(
                        cell,
                        side,
                        (i * CELL_M, (y + 0.5) * CELL_M),
                        False,
                        bool(self.v_walls[y, i]),
                    )
                )
        return out

    def posts_m(self) -> list[tuple[float, float]]:
        """A post stands at every cell corner (the kit's rule)."""
        return [
            (i * CELL_M, j * CELL_M) for j in range(self.height + 1) for i in range(self.width + 1)
        ]
