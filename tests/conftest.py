"""Shared fixtures and hypothesis strategies for the tests."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mazebot_lab.geometry import Cell
from mazebot_lab.maze.model import Maze

REPO_ROOT = Path(__file__).resolve().parent.parent


def shared_mazes_dir() -> Path:
    """The real competition mazes: $MAZEBOT_MAZES_DIR, else <repo>/../shared/mazes."""
    return Path(os.environ.get("MAZEBOT_MAZES_DIR", REPO_ROOT.parent / "shared" / "mazes"))


@pytest.fixture(scope="session")
def mazes_dir() -> Path:
    path = shared_mazes_dir()
    if not path.is_dir():
        pytest.skip(
            f"shared maze files not found at {path} (set MAZEBOT_MAZES_DIR to the folder "
            "of micromouse .txt mazes)"
        )
    return path


@st.composite
def closed_mazes(
    draw: st.DrawFn, min_side: int = 1, max_side: int = 20, square: int | None = None
) -> Maze:
    """A closed maze of random size with random inner partitions, start and goals."""
    width = square or draw(st.integers(min_side, max_side))
    height = square or draw(st.integers(min_side, max_side))
    h = np.ones((height + 1, width), dtype=bool)
    v = np.ones((height, width + 1), dtype=bool)
    h[1:height, :] = draw(arrays(np.bool_, (height - 1, width)))
    v[:, 1:width] = draw(arrays(np.bool_, (height, width - 1)))
    cells = st.tuples(st.integers(0, width - 1), st.integers(0, height - 1))
    start: Cell | None = draw(st.none() | cells)
    goals = sorted(draw(st.sets(cells, max_size=6)), key=lambda c: (c[1], c[0]))
    return Maze(width, height, h, v, start=start, goals=tuple(goals))
