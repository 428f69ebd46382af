"""Maze files: the micromouse text format, .num and .maz read back what was written, and
malformed files fail with errors that name the bad line, cell or value."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import closed_mazes
from hypothesis import given, settings
from hypothesis import strategies as st

from mazebot_lab.config.schema import MazeConfig
from mazebot_lab.errors import BadInputError, ConfigError, MazeFormatError, MazeValidationError
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, Heading
from mazebot_lab.maze.load import load_maze, load_maze_file
from mazebot_lab.maze.maz_format import parse_maz, write_maz
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.num_format import parse_num, write_num
from mazebot_lab.maze.render import render_text
from mazebot_lab.maze.text_format import parse_text, write_text

SMALL = """\
o---o---o---o
| S     | G |
o   o---o   o
|           |
o---o---o---o
"""


def same_walls(a: Maze, b: Maze) -> bool:
    return (
        (a.width, a.height) == (b.width, b.height)
        and np.array_equal(a.h_walls, b.h_walls)
        and np.array_equal(a.v_walls, b.v_walls)
    )


# --------------------------------------------------------------------------- text format


def test_the_first_line_is_the_north_edge_and_cell_0_0_the_south_west() -> None:
    maze = parse_text(SMALL, "small")
    assert (maze.width, maze.height) == (3, 2)
    assert maze.start == (0, 1)
    assert maze.goals == ((2, 1),)
    assert not maze.wall((0, 1), Heading.S)  # the gap under the S cell
    assert maze.wall((1, 1), Heading.S)  # the '---' under the middle cell
    assert not maze.wall((0, 0), Heading.E)
    assert maze.wall((1, 1), Heading.E)  # the '|' between the middle and the G cell


@settings(max_examples=100, deadline=None)
@given(closed_mazes())
def test_text_round_trip_keeps_walls_start_and_goals(maze: Maze) -> None:
    back = parse_text(write_text(maze))
    assert same_walls(back, maze)
    assert back.start == maze.start
    assert set(back.goals) == set(maze.goals)


@settings(max_examples=30, deadline=None)
@given(closed_mazes(max_side=8))
def test_crlf_and_trailing_whitespace_read_the_same(maze: Maze) -> None:
    text = write_text(maze)
    messy = "".join(line + "   \t\r\n" for line in text.splitlines())
    back = parse_text(messy)
    assert same_walls(back, maze)
    assert back.start == maze.start


def test_plus_posts_read_like_o_posts() -> None:
    assert same_walls(parse_text(SMALL.replace("o", "+")), parse_text(SMALL))


def test_wall_lines_may_lack_their_trailing_spaces() -> None:
    # the east side of the top-right cell is open: the line ends before its '|' column
    text = "o---o---o\n|      \no---o---o\n"
    maze = parse_text(text)
    assert (maze.width, maze.height) == (2, 1)
    assert not maze.wall((1, 0), Heading.E)


@pytest.mark.parametrize(
    ("text", "where", "named"),
    [
        (SMALL.replace("| G |", "| X |"), "line 2, column 11", "'X'"),
        (SMALL.replace("o   o---o   o", "o   o-- o   o"), "line 3, column 6", "'-- '"),
        (SMALL.replace("o   o---o   o", "o   o---o    "), "line 3, column 13", "found ' '"),
        (SMALL.replace("|           |", "|           |  |"), "line 4, column 14", "16 characters"),
        (SMALL.replace("| G |", "| G :"), "line 2, column 13", "':'"),
        ("o---o---\n|       |\no---o---o\n", "line 1", "4 * width + 1"),
        ("o---o---o\n|       |\n", "line 3", "south edge is missing"),
        (SMALL.replace("|           |", "| S         |"), "line 4, column 3", "second start"),
    ],
    ids=[
        "bad cell char",
        "broken wall",
        "missing post",
        "ragged line",
        "bad wall char",
        "north edge length",
        "even line count",
        "two starts",
    ],
)
def test_malformed_text_names_line_column_and_what_was_expected(
    text: str, where: str, named: str
) -> None:
    with pytest.raises(MazeFormatError) as err:
        parse_text(text, "bad")
    assert where in str(err.value)
    assert named in str(err.value)
    assert "'bad'" in str(err.value)


def test_empty_text_is_an_error() -> None:
    with pytest.raises(MazeFormatError, match="empty"):
        parse_text("\n \n", "blank")


# --------------------------------------------------------------------------- .num


@settings(max_examples=100, deadline=None)
@given(closed_mazes())
def test_num_round_trip_keeps_walls(maze: Maze) -> None:
    assert same_walls(parse_num(write_num(maze)), maze)


def test_num_lists_x_y_then_north_east_south_west() -> None:
    maze = parse_text(SMALL)
    lines = write_num(maze).splitlines()
    assert len(lines) == 6
    # cell (0, 1), the S cell: walls north and west, open east and south
    assert lines[1] == "0 1 1 0 0 1"


def test_num_wall_seen_differently_from_two_sides_names_both_cells() -> None:
    text = write_num(Maze.empty(2, 1)).replace("0 0 1 0 1 1", "0 0 1 1 1 1")
    with pytest.raises(MazeValidationError) as err:
        parse_num(text)
    assert "(0, 0)" in str(err.value)
    assert "(1, 0)" in str(err.value)


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("0 0 1 1 1 2\n", "is 2, expected 0 or 1"),
        ("0 0 1 1 1\n", "found 5"),
        ("0 0 1 1 1 one\n", "'0 0 1 1 1 one'"),
        ("0 0 1 0 1 1\n1 1 1 1 1 0\n", "cell (1, 0) is missing from a 2x2 maze"),
        ("0 0 1 1 1 1\n0 0 1 1 1 1\n", "cell (0, 0) is listed again"),
        ("", "no cells"),
    ],
    ids=["flag", "fields", "not a number", "missing cell", "duplicate", "empty"],
)
def test_malformed_num_names_the_value(text: str, named: str) -> None:
    with pytest.raises(MazeFormatError, match=named.replace("(", r"\(").replace(")", r"\)")):
        parse_num(text)


# --------------------------------------------------------------------------- .maz


@settings(max_examples=60, deadline=None)
@given(closed_mazes(square=16), st.sampled_from(["xy", "yx"]))
def test_maz_round_trip_and_byte_order_detection(maze: Maze, byte_order: str) -> None:
    data = write_maz(maze, byte_order)
    assert len(data) == 256
    assert same_walls(parse_maz(data, byte_order=byte_order), maze)
    # Read in the wrong order, a closed maze is one-sided or open unless every cell is boxed
    # in (then both readings are the same maze), so auto always finds the written one.
    assert same_walls(parse_maz(data), maze)


def test_maz_xy_puts_cell_x_y_at_byte_x_times_16_plus_y() -> None:
    maze = Maze.empty(16, 16)
    data = write_maz(maze, "xy")
    assert data[0 * 16 + 5] == 8  # cell (0, 5): west wall only
    assert data[5 * 16 + 0] == 4  # cell (5, 0): south wall only
    assert write_maz(maze, "yx")[0 * 16 + 5] == 4  # yx: index y*16+x, so (5, 0)


def test_maz_wrong_order_reading_is_one_sided() -> None:
    data = write_maz(Maze.empty(16, 16), "xy")
    with pytest.raises(MazeValidationError, match="one-sided wall"):
        parse_maz(data, byte_order="yx")


def test_maz_inconsistent_in_both_orders_is_a_format_error() -> None:
    data = bytearray(write_maz(Maze.empty(16, 16), "xy"))
    data[5 * 16 + 5] = 1  # a north wall that cell (5, 6) does not see
    with pytest.raises(MazeFormatError, match="either byte order"):
        parse_maz(bytes(data), "broken")


def test_maz_wrong_length_is_named() -> None:
    with pytest.raises(MazeFormatError, match="255 bytes"):
        parse_maz(bytes(255))


def test_maz_holds_16_by_16_only() -> None:
    with pytest.raises(MazeFormatError, match="8x8"):
        write_maz(Maze.empty(8, 8))


# --------------------------------------------------------------------------- files


def test_files_load_by_extension(tmp_path: Path) -> None:
    maze = parse_text(SMALL)
    (tmp_path / "a.txt").write_text(SMALL)
    (tmp_path / "a.map").write_text(SMALL)
    (tmp_path / "a.num").write_text(write_num(maze))
    for name in ("a.txt", "a.map", "a.num"):
        loaded = load_maze_file(tmp_path / name)
        assert same_walls(loaded, maze)
        assert loaded.name == "a"
    big = Maze.empty(16, 16)
    (tmp_path / "big.maz").write_bytes(write_maz(big, "yx"))
    assert same_walls(load_maze_file(tmp_path / "big.maz", byte_order="yx"), big)
    assert same_walls(load_maze_file(tmp_path / "big.maz"), big)


def test_unknown_extension_is_sniffed_or_named(tmp_path: Path) -> None:
    (tmp_path / "maze.dat").write_text(SMALL)
    assert load_maze_file(tmp_path / "maze.dat").width == 3
    (tmp_path / "maze.bin").write_bytes(write_maz(Maze.empty(16, 16)))
    assert load_maze_file(tmp_path / "maze.bin").width == 16
    (tmp_path / "notes.xyz").write_text("hello\n")
    with pytest.raises(MazeFormatError, match=r"'\.xyz'"):
        load_maze_file(tmp_path / "notes.xyz")
    with pytest.raises(MazeFormatError, match="'yaml'"):
        load_maze_file(tmp_path / "maze.dat", format="yaml")


def test_missing_file_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "nope.txt"
    with pytest.raises(MazeFormatError, match=f"maze file not found: '{missing}'"):
        load_maze_file(missing)


def test_a_directory_is_not_a_maze_file(tmp_path: Path) -> None:
    with pytest.raises(MazeFormatError, match="is a directory"):
        load_maze_file(tmp_path)


def test_non_utf8_text_is_named(tmp_path: Path) -> None:
    (tmp_path / "latin.txt").write_bytes(SMALL.encode() + b"\xe9\n")
    with pytest.raises(MazeFormatError, match="not UTF-8 text: byte 0xe9"):
        load_maze_file(tmp_path / "latin.txt")


def test_open_boundary_is_rejected_naming_cell_and_side(tmp_path: Path) -> None:
    (tmp_path / "open.txt").write_text(SMALL.replace("o---o---o---o\n| S", "o---o   o---o\n| S", 1))
    with pytest.raises(MazeValidationError, match=r"north side of cell \(1, 1\)"):
        load_maze_file(tmp_path / "open.txt")
    (tmp_path / "open2.txt").write_text(SMALL.replace("|           |", "            |"))
    with pytest.raises(MazeValidationError, match=r"west side of cell \(0, 0\)"):
        load_maze_file(tmp_path / "open2.txt")


def test_load_maze_takes_exactly_one_of_layout_and_path(tmp_path: Path) -> None:
    (tmp_path / "m.txt").write_text(SMALL)
    inline = load_maze(MazeConfig(name="inline", layout=SMALL), tmp_path)
    assert inline.name == "inline"
    from_file = load_maze(MazeConfig(name="file", path="m.txt"), tmp_path)
    assert from_file.name == "m"  # the `file` option names the maze after the file
    assert load_maze(MazeConfig(name="mine", path="m.txt"), tmp_path).name == "mine"
    assert same_walls(inline, from_file)
    for cfg in (MazeConfig(name="x"), MazeConfig(name="x", layout=SMALL, path="m.txt")):
        with pytest.raises(ConfigError, match=r"maze\.layout .* maze\.path"):
            load_maze(cfg, tmp_path)


# --------------------------------------------------------------------------- drawing


def test_render_text_shows_path_start_arrow_and_target() -> None:
    maze = parse_text(SMALL)
    text = render_text(
        maze,
        path=[(0, 1), (0, 0), (1, 0), (2, 0), (2, 1)],
        start=(0, 1),
        heading=Heading.S,
        target=(2, 1),
    )
    lines = text.splitlines()
    assert lines[1] == "| v     | T |"
    assert lines[3] == "| *   *   * |"
    assert render_text(maze, start=(0, 0)).splitlines()[3].startswith("| S ")
    assert lines[-1] == (
        "north up; v start facing S, * planned path, T target, o post, --- | partition"
    )


def test_draw_maze_puts_partitions_between_posts_in_metres() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mazebot_lab.maze.draw import draw_maze, draw_path

    maze = parse_text(SMALL)
    fig, ax = plt.subplots()
    try:
        draw_maze(ax, maze)
        draw_path(ax, [(0, 1), (0, 0)])
        partitions, posts = ax.collections
        assert len(partitions.get_paths()) == int(maze.h_walls.sum() + maze.v_walls.sum())
        assert len(posts.get_paths()) == (maze.width + 1) * (maze.height + 1)
        extents = partitions.get_paths()[0].get_extents()
        assert extents.width == pytest.approx(CELL_M - POST_M)
        assert extents.height == pytest.approx(PARTITION_THICKNESS_M)
        assert ax.get_aspect() == 1.0
        (line,) = ax.lines
        assert np.asarray(line.get_xydata())[0] == pytest.approx([0.5 * CELL_M, 1.5 * CELL_M])
    finally:
        plt.close(fig)


def test_the_maze_package_does_not_import_matplotlib() -> None:
    code = (
        "import sys, mazebot_lab.maze.load, mazebot_lab.maze.render; "
        "sys.exit('matplotlib' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# --------------------------------------------------------------------------- any input


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="o+-| SGx\t\r\n", max_size=200))
def test_any_text_reads_or_fails_with_a_maze_error(text: str) -> None:
    try:
        maze = parse_text(text)
    except BadInputError:
        return
    assert same_walls(parse_text(write_text(maze)), maze)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.integers(-2, 3), min_size=5, max_size=7), max_size=12))
def test_any_num_lines_read_or_fail_with_a_maze_error(rows: list[list[int]]) -> None:
    try:
        maze = parse_num("\n".join(" ".join(map(str, row)) for row in rows))
    except BadInputError:
        return
    assert same_walls(parse_num(write_num(maze)), maze)


def test_a_num_line_claiming_a_huge_maze_fails_fast() -> None:
    with pytest.raises(MazeFormatError, match=r"cell \(1, 0\) is missing from a 1000001x1000001"):
        parse_num("0 0 1 1 1 1\n1000000 1000000 1 1 1 1\n")


@settings(max_examples=200, deadline=None)
@given(st.binary(min_size=256, max_size=256))
def test_any_256_bytes_read_or_fail_with_a_maze_error(data: bytes) -> None:
    try:
        maze = parse_maz(data)
    except BadInputError:
        return
    maze.validate()  # auto only keeps a closed, consistent reading
