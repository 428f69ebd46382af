"""Loading logs into pandas: truncated logs read up to their last whole chunk, bad files
give one clear error that names them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.writer import Writer

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import (
    load_log,
    load_topic,
    read_info,
    read_metadata,
    require_mazebot_log,
)
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import ENCODERS, EVENTS, MAGNETOMETER, REFLECTANCE

META = {"config": "seed: 1\n", "seed": "1"}
PERIOD_NS = 50_000_000  # 20 Hz


def record_sensors(path: Path, n: int) -> None:
    """n readings at 20 Hz on three sensor topics; message i carries i in every field."""
    with Recorder(path, META) as rec:
        for i in range(n):
            t = i * PERIOD_NS
            rec.write(REFLECTANCE, t, {"t_s": t / 1e9, "front_left_us": i, "front_right_us": i,
                                       "side_left_us": i, "side_right_us": i})  # fmt: skip
            rec.write(MAGNETOMETER, t, {"x_uT": float(i), "y_uT": -float(i), "z_uT": 0.5})
            rec.write(ENCODERS, t, {"left": i, "right": i, "left_total": i, "right_total": i})


@pytest.fixture(scope="module")
def sensor_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("logs") / "sensors.mcap"
    record_sensors(path, 3000)  # about 40 chunks of 64 KiB before compression
    return path


def test_topics_are_indexed_by_log_time_in_seconds(sensor_log: Path) -> None:
    log = load_log(sensor_log)
    assert set(log) == {REFLECTANCE, MAGNETOMETER, ENCODERS}
    refl = log[REFLECTANCE]
    assert refl.index.name == "t_s"
    np.testing.assert_allclose(refl.index.to_numpy(), np.arange(3000) * 0.05)
    assert "t_s" not in refl.columns  # the payload's t_s is the index
    assert list(refl.columns) == [
        "front_left_us",
        "front_right_us",
        "side_left_us",
        "side_right_us",
    ]
    assert refl["front_left_us"].dtype == np.int64
    assert log[MAGNETOMETER]["y_uT"].iloc[-1] == -2999.0


def test_load_topic_reads_one_topic_and_names_the_missing_one(sensor_log: Path) -> None:
    enc = load_topic(sensor_log, ENCODERS)
    assert enc["right_total"].tolist() == list(range(3000))
    with pytest.raises(LogError) as e:
        load_topic(sensor_log, "/truth/pose")
    message = str(e.value)
    assert "'/truth/pose'" in message and str(sensor_log) in message
    assert (
        "topics present: /sensors/reflectance, /sensors/magnetometer, /sensors/encoders" in message
    )


def test_info_counts_messages_per_topic_and_the_time_span(sensor_log: Path) -> None:
    info = read_info(sensor_log)
    assert info.topics == {REFLECTANCE: 3000, MAGNETOMETER: 3000, ENCODERS: 3000}
    assert info.start_ns == 0 and info.end_ns == 2999 * PERIOD_NS
    assert info.duration_s == pytest.approx(149.95)
    assert info.truncated is False
    assert info.mazebot is not None and info.mazebot["seed"] == "1"


# --------------------------------------------------------------------------- truncated logs


def chunk_ends(path: Path) -> list[int]:
    """Byte offsets where each chunk record of a finished log ends."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return sorted(c.chunk_start_offset + c.chunk_length for c in summary.chunk_indexes)


def test_a_cut_log_loads_exactly_its_whole_chunks(sensor_log: Path, tmp_path: Path) -> None:
    data = sensor_log.read_bytes()
    full = load_log(sensor_log)[REFLECTANCE]["front_left_us"].tolist()
    ends = chunk_ends(sensor_log)
    assert len(ends) > 10
    cut = tmp_path / "cut.mcap"
    previous = -1
    for k, end in enumerate(ends):
        next_end = ends[k + 1] if k + 1 < len(ends) else len(data)
        counts = []
        for at in (end, (end + next_end) // 2, next_end - 1):
            cut.write_bytes(data[:at])
            values = load_log(cut).get(REFLECTANCE)
            loaded = [] if values is None else values["front_left_us"].tolist()
            assert loaded == full[: len(loaded)]  # a prefix of what was recorded
            counts.append(len(loaded))
        assert counts[0] == counts[1] == counts[2] > previous  # chunk k+1 is all or nothing
        previous = counts[0]
    assert previous == len(full)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.data())
def test_a_log_cut_anywhere_never_raises(
    sensor_log: Path, tmp_path: Path, data: st.DataObject
) -> None:
    raw = sensor_log.read_bytes()
    at = data.draw(st.integers(8, len(raw)), label="cut at byte")
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[:at])
    log = load_log(cut)
    info = read_info(cut)
    assert info.truncated == (at < len(raw))
    assert sum(len(df) for df in log.values()) == info.message_count
    if at > 300:  # past the header and the metadata record, written first
        assert read_metadata(cut)["mazebot_lab"]["seed"] == "1"


# --------------------------------------------------------------------------- bad files


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"", "is empty, not an MCAP file"),
        (b"maze:\n  name: lab3\n", "is not an MCAP file (it starts with b'maze:\\n  '"),
        (
            bytes(np.random.default_rng(5).integers(0, 256, 4096, dtype=np.uint8)),
            "not an MCAP file",
        ),
        (b"\x89MCAP", "not an MCAP file"),
    ],
    ids=["empty", "text", "random bytes", "half a magic"],
)
def test_a_file_that_is_not_mcap_is_named(tmp_path: Path, content: bytes, expected: str) -> None:
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    for read in (load_log, read_info, read_metadata, require_mazebot_log):
        with pytest.raises(LogError) as e:
            read(path)
        assert expected in str(e.value) and str(path) in str(e.value)


def test_random_bytes_after_a_valid_magic_never_raise(tmp_path: Path) -> None:
    rng = np.random.default_rng(11)
    path = tmp_path / "noise.mcap"
    for _ in range(50):
        noise = bytes(rng.integers(0, 256, int(rng.integers(0, 2000)), dtype=np.uint8))
        path.write_bytes(b"\x89MCAP0\r\n" + noise)
        assert load_log(path) == {}
        assert read_info(path).truncated


def test_missing_file_and_directory_are_named(tmp_path: Path) -> None:
    with pytest.raises(LogError, match=r"log file '.*nowhere\.mcap' does not exist"):
        load_log(tmp_path / "nowhere.mcap")
    with pytest.raises(LogError, match="is a directory"):
        load_topic(tmp_path, EVENTS)


def write_foreign_log(path: Path) -> None:
    """An MCAP file from some other program: no mazebot_lab metadata, its own topics."""
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(library="someone-else")
        js = w.register_schema("Thing", "jsonschema", b'{"type": "object"}')
        thing = w.register_channel("/thing", "json", js)
        proto = w.register_schema("pkg.Msg", "protobuf", b"\x00")
        binary = w.register_channel("/binary", "protobuf", proto)
        for i in range(5):
            w.add_message(thing, i * 1000, json.dumps({"n": i, "label": "x"}).encode(), i * 1000)
            w.add_message(binary, i * 1000, b"\x08\x01", i * 1000)
        w.add_metadata("theirs", {"k": "v"})
        w.finish()  # type: ignore[no-untyped-call]


def test_another_programs_mcap_loads_but_is_not_a_mazebot_log(tmp_path: Path) -> None:
    path = tmp_path / "foreign.mcap"
    write_foreign_log(path)
    log = load_log(path)
    assert list(log) == ["/thing"]  # its protobuf schema is no descriptor set: left out
    assert log["/thing"]["n"].tolist() == [0, 1, 2, 3, 4]
    assert read_metadata(path) == {"theirs": {"k": "v"}}
    with pytest.raises(LogError, match=r"foreign\.mcap' is not a mazebot_lab log"):
        require_mazebot_log(path)
    with pytest.raises(LogError, match=r"'/binary'.*schema 'pkg.Msg' does not load"):
        load_topic(path, "/binary")
    assert read_info(path).mazebot is None
