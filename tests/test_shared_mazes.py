"""Real micromouse competition mazes load as they are, quirks included (CRLF, unreachable
cells, small active areas in a large grid, no S or G), and match their manifest."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import shared_mazes_dir

from mazebot_lab.geometry import Cell
from mazebot_lab.maze.load import load_maze_file
from mazebot_lab.maze.model import Maze


@dataclass(frozen=True)
class ManifestRow:
    file: str
    grid: tuple[int, int]  # cells the file encodes, W x H
    active: tuple[int, int]  # bounding box of the cells reachable from the start
    reachable: int | None  # how many cells are reachable, where the manifest says
    goals: frozenset[Cell]  # empty where the file has no G


def _size(text: str) -> tuple[int, int]:
    found = re.match(r"\s*(\d+)x(\d+)", text)
    assert found is not None, f"unexpected size column {text!r}"
    return int(found[1]), int(found[2])


def _goals(text: str) -> frozenset[Cell]:
    """``4: x7-8,y7-8`` -> the cells of that range; ``none (...)`` -> no cells."""
    found = re.match(r"\s*\d+: x(\d+)-(\d+),y(\d+)-(\d+)", text)
    if found is None:
        assert text.strip().startswith("none"), f"unexpected goal column {text!r}"
        return frozenset()
    x0, x1, y0, y1 = (int(g) for g in found.groups())
    return frozenset((x, y) for x in range(x0, x1 + 1) for y in range(y0, y1 + 1))


def read_manifest(path: Path) -> list[ManifestRow]:
    rows = []
    for line in path.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        file, _source, grid, active, goals, *_ = (f.strip() for f in line.split("|"))
        count = re.search(r"\((\d+) reachable\)", active)
        rows.append(
            ManifestRow(
                file, _size(grid), _size(active), int(count[1]) if count else None, _goals(goals)
            )
        )
    return rows


def _collected_rows() -> list[ManifestRow]:
    manifest = shared_mazes_dir() / "MANIFEST.txt"
    return read_manifest(manifest) if manifest.is_file() else []


ROWS = _collected_rows()


def start_of(maze: Maze) -> Cell:
    """The S cell, else (0, 0): the micromouse convention the task defaults follow."""
    return maze.start if maze.start is not None else (0, 0)


def nearest_centre(maze: Maze) -> Cell:
    cx, cy = (maze.width - 1) / 2, (maze.height - 1) / 2
    return min(maze.goals, key=lambda g: ((g[0] - cx) ** 2 + (g[1] - cy) ** 2, g))


def test_the_manifest_lists_every_maze_file(mazes_dir: Path) -> None:
    files = {p.name for p in mazes_dir.glob("*.txt")} - {"MANIFEST.txt"}
    assert files == {row.file for row in read_manifest(mazes_dir / "MANIFEST.txt")}
    assert len(files) >= 30


@pytest.mark.parametrize(
    "row",
    [pytest.param(row, id=row.file) for row in ROWS]
    or [
        pytest.param(
            None, marks=pytest.mark.skip(reason=f"no MANIFEST.txt in {shared_mazes_dir()}")
        )
    ],
)
def test_competition_maze_loads_and_matches_its_manifest(mazes_dir: Path, row: ManifestRow) -> None:
    maze = load_maze_file(mazes_dir / row.file)  # validated: closed
    assert maze.name == Path(row.file).stem
    assert (maze.width, maze.height) == row.grid
    assert set(maze.goals) == row.goals

    reachable = np.argwhere(maze.distances_from(start_of(maze)) >= 0)  # rows of (y, x)
    box = reachable.max(axis=0) - reachable.min(axis=0) + 1
    assert (int(box[1]), int(box[0])) == row.active
    if row.reachable is not None:
        assert len(reachable) == row.reachable

    if maze.goals:
        goal = nearest_centre(maze)
        length = maze.shortest_path_length(start_of(maze), goal)
        assert length is not None and length > 0


def test_crlf_file_reads_like_the_others(mazes_dir: Path) -> None:
    raw = (mazes_dir / "br2025-robochallenge-day1.txt").read_bytes()
    assert b"\r\n" in raw, "the manifest's CRLF file should still have CRLF line endings"
    assert load_maze_file(mazes_dir / "br2025-robochallenge-day1.txt").width == 16
