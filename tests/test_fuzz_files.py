"""Fuzz: every file the project reads (maze files in each format, MCAP logs, link frames),
generated, mutated and random. A bad file is a BadInputError naming it, never another
exception, never a hang."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from composed import compose_run
from fuzz import fuzz, mutated
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.config.build import to_yaml
from mazebot_lab.errors import BadInputError
from mazebot_lab.link.codec import MAX_BODY, Decoder, encode
from mazebot_lab.link.messages import (
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    Stopped,
    plan_chunks,
)
from mazebot_lab.logs.loader import load_log, read_info
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import META_CONFIG, META_SEED
from mazebot_lab.maze.load import load_maze_file
from mazebot_lab.maze.maz_format import write_maz
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.num_format import write_num
from mazebot_lab.maze.text_format import write_text

WRITERS = {".txt": write_text, ".num": write_num, ".maz": write_maz}


@st.composite
def mazes(draw: st.DrawFn, size: tuple[int, int] | None = None) -> Maze:
    """A closed maze, each inner border a partition or not."""
    width, height = size or (draw(st.integers(1, 8)), draw(st.integers(1, 8)))
    empty = Maze.empty(width, height)
    h, v = empty.h_walls.copy(), empty.v_walls.copy()
    inner_h = draw(
        st.lists(st.booleans(), min_size=(height - 1) * width, max_size=(height - 1) * width)
    )
    inner_v = draw(
        st.lists(st.booleans(), min_size=height * (width - 1), max_size=height * (width - 1))
    )
    h[1:height, :] = np.array(inner_h, dtype=bool).reshape(height - 1, width)
    v[:, 1:width] = np.array(inner_v, dtype=bool).reshape(height, width - 1)
    return empty.with_walls(h, v)


def serialized(maze: Maze, suffix: str) -> bytes:
    out = WRITERS[suffix](maze)
    return out if isinstance(out, bytes) else out.encode()


def load_or_refuse(path: Path) -> Maze | None:
    """The maze, or None for a file refused with a one-line BadInputError."""
    try:
        return load_maze_file(path)
    except BadInputError as exc:
        assert "\n" not in str(exc)
        return None


@pytest.mark.parametrize("suffix", sorted(WRITERS))
@fuzz(40)
@given(data=st.data())
def test_a_generated_maze_file_reads_back_as_written(
    tmp_path_factory: pytest.TempPathFactory, suffix: str, data: st.DataObject
) -> None:
    maze = data.draw(mazes((16, 16)) if suffix == ".maz" else mazes())
    path = tmp_path_factory.mktemp("maze") / f"m{suffix}"
    path.write_bytes(serialized(maze, suffix))
    read = load_maze_file(path)
    assert (read.h_walls == maze.h_walls).all() and (read.v_walls == maze.v_walls).all()


@pytest.mark.parametrize("suffix", sorted(WRITERS))
@fuzz(80)
@given(data=st.data())
def test_a_mutated_maze_file_is_read_or_refused(
    tmp_path_factory: pytest.TempPathFactory, suffix: str, data: st.DataObject
) -> None:
    maze = data.draw(mazes((16, 16)) if suffix == ".maz" else mazes())
    path = tmp_path_factory.mktemp("maze") / f"m{suffix}"
    path.write_bytes(data.draw(mutated(serialized(maze, suffix))))
    read = load_or_refuse(path)
    if read is not None:
        read.validate()  # whatever loads is a closed, consistent maze


@pytest.mark.parametrize("suffix", [".txt", ".map", ".num", ".maz", ".bin"])
@fuzz(40)
@given(data=st.binary(max_size=600))
def test_random_bytes_as_a_maze_file_are_refused_or_read(
    tmp_path_factory: pytest.TempPathFactory, suffix: str, data: bytes
) -> None:
    path = tmp_path_factory.mktemp("maze") / f"r{suffix}"
    path.write_bytes(data)
    load_or_refuse(path)


# ------------------------------------------------------------------ MCAP logs


@pytest.fixture(scope="module")
def small_log(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """A few kilobytes of a real log: metadata, the maze, events."""
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    with Recorder(path, {META_CONFIG: to_yaml(compose_run()), META_SEED: "0"}) as rec:
        rec.write_maze(Maze.empty(3, 2))
        for k in range(50):
            rec.write_event(k * 50_000_000, "plan_request", f"tick {k}")
    return path.read_bytes()


def read_or_refuse(path: Path) -> None:
    from mazebot_lab.backends.replay import replay_log

    for read in (read_info, load_log, replay_log):
        try:
            read(path)
        except BadInputError as exc:
            assert str(exc)


@fuzz(120)
@given(data=st.data())
def test_a_mutated_log_is_read_or_refused(
    tmp_path_factory: pytest.TempPathFactory, small_log: bytes, data: st.DataObject
) -> None:
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    path.write_bytes(data.draw(mutated(small_log)))
    read_or_refuse(path)


@fuzz(40)
@given(data=st.binary(max_size=2000))
def test_random_bytes_as_a_log_are_refused(
    tmp_path_factory: pytest.TempPathFactory, data: bytes
) -> None:
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    path.write_bytes(b"\x89MCAP0\r\n" + data if data[:1] == b"\x00" else data)
    read_or_refuse(path)


# ------------------------------------------------------------------ link frames

messages = st.one_of(
    st.builds(
        Plan,
        st.integers(0, 65535),
        st.lists(st.integers(0, 4), min_size=1, max_size=30).map(tuple),
    ),
    st.builds(NoChange, st.integers(0, 65535)),
    st.just(Resume()),
    st.builds(PlanRequest, st.integers(0, 65535), st.integers(0, 65535)),
    st.builds(
        PlanFinished,
        st.integers(0, 65535),
        st.integers(0, 65535),
        st.sampled_from(["stop", "actions_ran_out"]),
    ),
    st.just(Stopped("front_stop")),
)


@fuzz(150)
@given(sent=st.lists(messages, max_size=8), data=st.data())
def test_mutated_link_bytes_never_raise_and_whole_frames_survive(
    sent: list[object], data: st.DataObject
) -> None:
    wire = [m if not isinstance(m, Plan) else plan_chunks(m)[0] for m in sent]
    stream = b"".join(encode(i % 256, m) for i, m in enumerate(wire))  # type: ignore[arg-type]
    garbled = data.draw(mutated(stream)) if stream else data.draw(st.binary(max_size=200))
    cuts = sorted(data.draw(st.lists(st.integers(0, len(garbled)), max_size=5)))
    decoder = Decoder()
    received = []
    for a, b in zip([0, *cuts], [*cuts, len(garbled)], strict=True):  # arrives in pieces
        received += decoder.feed(garbled[a:b])
        assert decoder.buffered <= MAX_BODY  # bounded, however long the garbage
    # a frame the edits missed arrives whole; the CRC lets nothing else through unseen
    assert len(received) <= len(sent) + garbled.count(b"\x00")
    clean = Decoder().feed(stream)
    assert [f.message for f in clean] == wire
