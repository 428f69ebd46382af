"""The 256-byte .maz format: a classic 16 x 16 maze, one byte of wall bits per cell.

Bits N=1, E=2, S=4, W=8. Byte order ``xy`` puts cell (x, y) at index x * 16 + y (the
common one); ``yx`` puts it at y * 16 + x (files in that order exist too).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from mazebot_lab.errors import MazeFormatError, MazeValidationError
from mazebot_lab.maze.model import Maze

SIDE_CELLS = 16
MAZ_BYTES = SIDE_CELLS * SIDE_CELLS
BYTE_ORDERS = ("xy", "yx")


def _cell_bits(data: bytes, byte_order: str) -> npt.NDArray[np.uint8]:
    """Wall bits indexed ``[y, x]``, the layout Maze.from_cell_walls takes."""
    grid: npt.NDArray[np.uint8] = np.frombuffer(data, dtype=np.uint8).reshape(
        SIDE_CELLS, SIDE_CELLS
    )
    return grid.T if byte_order == "xy" else grid


def _decode(data: bytes, name: str, byte_order: str) -> Maze:
    """The maze in one byte order; raises MazeValidationError if it is one-sided or open."""
    maze = Maze.from_cell_walls(_cell_bits(data, byte_order), name=name)
    maze.validate()
    return maze


def parse_maz(data: bytes, name: str = "unnamed", byte_order: str = "auto") -> Maze:
    """Read a .maz file; ``byte_order`` is xy, yx or auto (the consistent one, xy first)."""
    if len(data) != MAZ_BYTES:
        raise MazeFormatError(
            f"maze {name!r}: a .maz file is {MAZ_BYTES} bytes (16 x 16 cells), "
            f"this one is {len(data)} bytes"
        )
    if byte_order in BYTE_ORDERS:
        return Maze.from_cell_walls(_cell_bits(data, byte_order), name=name)
    if byte_order != "auto":
        raise MazeFormatError(
            f"maze {name!r}: byte order {byte_order!r} is not one of auto, xy, yx"
        )
    reasons = []
    for order in BYTE_ORDERS:
        try:
            return _decode(data, name, order)
        except MazeValidationError as err:
            reasons.append(f"as {order}: {err}")
    raise MazeFormatError(
        f"maze {name!r}: the .maz walls are not consistent from both sides and closed "
        f"in either byte order ({'; '.join(reasons)})"
    )


def write_maz(maze: Maze, byte_order: str = "xy") -> bytes:
    """The 256 bytes of a 16 x 16 maze in the given byte order."""
    if (maze.width, maze.height) != (SIDE_CELLS, SIDE_CELLS):
        raise MazeFormatError(
            f"maze {maze.name!r} is {maze.width}x{maze.height}; a .maz file holds 16x16 only"
        )
    if byte_order not in BYTE_ORDERS:
        raise MazeFormatError(f"byte order {byte_order!r} is not one of xy, yx")
    bits = maze.cell_walls()  # [y, x]
    return (bits.T if byte_order == "xy" else bits).tobytes()
