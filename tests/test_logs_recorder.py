"""The recorder writes the topics and fields of DESIGN section 3, each valid for its schema."""

from __future__ import annotations

import enum
import json
import math
import os
import re
import signal
import tempfile
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from conftest import closed_mazes
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.records import Channel, Schema
from mcap_protobuf.decoder import DecoderFactory
from test_link_codec import messages as link_messages

from mazebot_lab import __version__
from mazebot_lab.errors import RunInterrupted
from mazebot_lab.geometry import CELL_M, POST_M, Pose
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import LogReader, RawMessage, load_log, read_metadata
from mazebot_lab.logs.recorder import Recorder, epoch_ns, git_commit, install_signal_close
from mazebot_lab.logs.topics import (
    CAMERA_CALIBRATION,
    CAMERA_IMAGE,
    CAMERA_POSE,
    CAMERA_POSE_IN_FRAME,
    CONTROL_STATE,
    ENCODERS,
    EVENT_LOG,
    EVENTS,
    FOXGLOVE_UNREADABLE,
    LINK,
    MAGNETOMETER,
    MAZE,
    METADATA_NAME,
    REFLECTANCE,
    SCENE_MAZE,
    SCENE_ROBOT,
    SCENE_TRAIL,
    TF,
    TOPICS,
    TRUTH_POSE,
)
from mazebot_lab.logs.trail import TRAIL_Z_M, Trail
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import MotorCommand, SensorFrame

META = {"config": "maze:\n  name: lab3\nseed: 7\n", "seed": "7"}
TOPICS_BY_SCHEMA = {t.schema_name: t.schema_encoding for t in TOPICS.values()}

# --------------------------------------------------------------------------- a tiny validator

_TYPES: dict[str, Any] = {
    "object": dict,
    "array": list,
    "string": str,
    "boolean": bool,
    "null": type(None),
}


def _is_type(value: Any, name: str) -> bool:
    if name == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if name == "number":
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, _TYPES[name])


def violations(value: Any, schema: dict[str, Any], where: str = "$") -> list[str]:
    """What is wrong with ``value`` under the subset of JSON Schema the log's schemas use:
    type, enum, properties, required, additionalProperties: false, items, min/maxItems.
    A null that a field's enum lists stands for itself: the type names the field's other
    values (Foxglove reads one type a field; topics.py)."""
    errors: list[str] = []
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{where}: {value!r} not in {schema['enum']}")
    if value is None and None in schema.get("enum", ()):
        return errors
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not any(_is_type(value, t) for t in types):
            return [*errors, f"{where}: {value!r} is not {schema['type']}"]
    if isinstance(value, dict):
        props = schema.get("properties", {})
        errors += [f"{where}: missing {k!r}" for k in schema.get("required", []) if k not in value]
        if schema.get("additionalProperties") is False:
            errors += [f"{where}: unexpected {k!r}" for k in value if k not in props]
        for k, v in value.items():
            if k in props:
                errors += violations(v, props[k], f"{where}.{k}")
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", 1 << 62):
            errors.append(f"{where}: {len(value)} items")
        if "items" in schema:
            for i, v in enumerate(value):
                errors += violations(v, schema["items"], f"{where}[{i}]")
    return errors


def test_the_validator_catches_what_it_checks() -> None:
    schema = TOPICS[TRUTH_POSE].schema
    good = {"x_m": 0.1, "y_m": 0.2, "theta_rad": 0.0, "cell": [0, 1]}
    assert violations(good, schema) == []
    assert violations({**good, "cell": [0]}, schema)
    assert violations({**good, "cell": [0.5, 1]}, schema)
    assert violations({**good, "x_cm": 1.0}, schema)
    assert violations({k: v for k, v in good.items() if k != "x_m"}, schema)
    assert violations({**good, "x_m": "0.1"}, schema)
    assert violations({"operation": "dancing"}, TOPICS[CONTROL_STATE].schema)


_FOXGLOVE_TYPES = {"boolean", "string", "number", "integer", "object", "array"}


def foxglove_unreadable(schema: dict[str, Any], where: str = "$") -> list[str]:
    """The fields whose types Foxglove's JSON Schema reader does not know: it wants one type
    of these a field, an object's fields alike, an array's items of a type other than
    array (its rule, written out here; not its code)."""
    problems = []
    for name, prop in schema.get("properties", {}).items():
        kind = prop.get("type")
        at = f"{where}.{name}"
        if not isinstance(kind, str) or kind not in _FOXGLOVE_TYPES:
            problems.append(f"{at}: type {kind!r}")
        elif kind == "object":
            problems += foxglove_unreadable(prop, at)
        elif kind == "array":
            items = prop.get("items", {})
            item_kind = items.get("type")
            if not isinstance(item_kind, str) or item_kind not in _FOXGLOVE_TYPES - {"array"}:
                problems.append(f"{at}: items of type {items.get('type')!r}")
            elif items.get("type") == "object":
                problems += foxglove_unreadable(items, f"{at}[]")
    return problems


def test_foxglove_reads_the_schema_of_every_topic_its_layout_can_show() -> None:
    json_topics = {name: t for name, t in TOPICS.items() if t.schema is not None}
    for name, topic in json_topics.items():
        assert topic.schema is not None
        problems = foxglove_unreadable(topic.schema)
        if name in FOXGLOVE_UNREADABLE:
            assert problems, f"{name} is readable now: take it off FOXGLOVE_UNREADABLE"
        else:
            assert problems == [], f"{name}: {problems}"
    # the rule catches what Foxglove refused before (an enum with no type, a union, 2-D)
    assert foxglove_unreadable({"properties": {"op": {"enum": ["a", "b"]}}})
    assert foxglove_unreadable({"properties": {"p": {"type": ["object", "string"]}}})
    nested = {"type": "array", "items": {"type": "array", "items": {"type": "boolean"}}}
    assert foxglove_unreadable({"properties": {"walls": nested}})


# --------------------------------------------------------------------------- a sample run


def frame(i: int, off: bool) -> SensorFrame:
    td = (i % 2000, (3 * i) % 2000, 40 + i % 7, 2000)
    return SensorFrame(
        t_s=i * 0.05,
        td_us=td,
        mag_uT=(12.5 + i, -310.25, 44.0 - i / 8),
        enc_left=i,
        enc_right=2 * i,
        td_off_us=(1999, 1998, 1997, 1996) if off else None,
    )


def sample_jpeg() -> bytes:
    """An 8x6 grey frame as JPEG (a camera frame's stand-in)."""
    ok, data = cv2.imencode(".jpg", np.arange(48, dtype=np.uint8).reshape(6, 8) * 5)
    assert ok
    return bytes(data.tobytes())


def record_sample_run(path: Path, n: int) -> Maze:
    """A short run that uses every topic and every helper."""
    maze = Maze.empty(3, 2, name="tiny")
    with Recorder(path, META) as rec:
        rec.write_maze(maze)
        rec.write_robot_model((0.110, 0.094, 0.083))
        for i in range(n):
            t_ns = i * 50_000_000
            rec.write_frame(t_ns, frame(i, off=i % 2 == 1), (i % 15, i % 13))
            rec.write_control_state(
                t_ns,
                "exit_cell",
                i,
                i % 5,
                ("KD", "TL", "TR", None)[i % 4],
                MotorCommand(90, 50, 1, 0),
            )
            pose = Pose(0.092 + i * 1e-3, 0.092, math.pi / 2 - i * 1e-2)
            rec.write_pose(t_ns, pose, (0, 0))
            rec.write_pose(t_ns, pose, (0, 0), topic=CAMERA_POSE, transform=False)
        rec.write_link(0, "host_to_robot", "plan", {"actions": [0, 1, 4]})
        rec.write_link(1, "robot_to_host", "raw", "P?")
        rec.write_event(2, "border_detected", "cell (0, 1)")
        rec.write_camera_image(
            0, sample_jpeg(), (8, 6), [[10.0, 0, 3.5], [0, 10.0, 2.5], [0, 0, 1]], [0.1, 0, 0, 0, 0]
        )
    return maze


def test_every_message_validates_against_the_schema_in_the_log(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    record_sample_run(path, 20)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    seen: set[str] = set()
    decoders = DecoderFactory()
    for record in LogReader(path).records():
        if isinstance(record, RawMessage):
            channel = channels[record.channel_id]
            schema = schemas[channel.schema_id]
            if schema.encoding == "protobuf":  # Foxglove's: it must decode with its schema
                decode = decoders.decoder_for("protobuf", schema)
                assert decode is not None
                assert decode(record.data).ByteSize() == len(record.data)
            else:
                message = json.loads(record.data)
                assert violations(message, json.loads(schema.data), channel.topic) == []
            seen.add(channel.topic)
        elif isinstance(record, Schema):
            assert record.encoding == TOPICS_BY_SCHEMA[record.name]
            schemas[record.id] = record
        elif isinstance(record, Channel):
            assert record.message_encoding == TOPICS[record.topic].message_encoding
            channels[record.id] = record
    assert seen == set(TOPICS)


def test_foxglove_topics_carry_the_well_known_schemas_in_protobuf() -> None:
    expected = {
        SCENE_MAZE: "foxglove.SceneUpdate",
        SCENE_ROBOT: "foxglove.SceneUpdate",
        SCENE_TRAIL: "foxglove.SceneUpdate",
        TF: "foxglove.FrameTransform",
        EVENT_LOG: "foxglove.Log",
        CAMERA_POSE_IN_FRAME: "foxglove.PoseInFrame",
        CAMERA_IMAGE: "foxglove.CompressedImage",
        CAMERA_CALIBRATION: "foxglove.CameraCalibration",
    }
    for topic, name in expected.items():
        assert TOPICS[topic].schema_name == name
        assert TOPICS[topic].schema_encoding == TOPICS[topic].message_encoding == "protobuf"
    # the official descriptor set, not a hand-written subset: it names every entity field
    descriptor = TOPICS[SCENE_MAZE].schema_bytes
    for field in (b"arrows", b"cubes", b"spheres", b"cylinders", b"lines", b"triangles", b"texts"):
        assert field in descriptor


def test_events_are_also_foxglove_logs_and_camera_poses_poses_in_frame(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    record_sample_run(path, 3)
    log = load_log(path)
    events = log[EVENT_LOG]
    assert events[["level", "name", "message"]].values.tolist() == [
        ["INFO", "border_detected", "cell (0, 1)"]
    ]
    assert log[EVENTS].index.tolist() == events.index.tolist()
    camera = log[CAMERA_POSE]
    in_frame = log[CAMERA_POSE_IN_FRAME]
    np.testing.assert_allclose(in_frame["x_m"], camera["x_m"])
    np.testing.assert_allclose(in_frame["theta_rad"], camera["theta_rad"])
    assert set(in_frame["frame_id"]) == {"maze"}


def test_log_time_is_the_epoch_plus_sim_time_and_loads_as_sim_time(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    epoch = epoch_ns("2026-01-01T00:00:00Z")
    assert epoch == 1_767_225_600 * 10**9
    with Recorder(path, META, epoch_ns=epoch) as rec:
        rec.write_event(2_500_000_000, "collision", "post")
    times = [r.log_time_ns for r in LogReader(path).records() if isinstance(r, RawMessage)]
    assert times == [epoch + 2_500_000_000] * 2
    assert load_log(path)[EVENTS].index.tolist() == [2.5]
    assert load_log(path)[EVENT_LOG]["level"].tolist() == ["WARNING"]
    assert read_metadata(path)[METADATA_NAME]["log_epoch_ns"] == str(epoch)
    for bad in ("2026-01-01", "yesterday", "1969-12-31T00:00:00Z"):
        with pytest.raises(LogError, match=r"backend\.log_epoch"):
            epoch_ns(bad)


def test_each_trail_message_holds_the_whole_path_so_far(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with Recorder(path, META) as rec:
        for i in range(101):  # 5 s at 20 Hz, 1.2 cm a tick along x
            rec.write_pose(i * 50_000_000, Pose(0.1 + i * 0.012, 0.092, 0.0), (0, 0))
    decode = None
    trail_channel = None
    paths = []
    for record in LogReader(path).records():
        if isinstance(record, Schema) and record.name == "foxglove.SceneUpdate":
            decode = DecoderFactory().decoder_for("protobuf", record)
        if isinstance(record, Channel) and record.topic == SCENE_TRAIL:
            trail_channel = record.id
        if isinstance(record, RawMessage) and record.channel_id == trail_channel:
            assert decode is not None
            update = decode(record.data)
            (line,) = update.entities[0].lines
            paths.append((record.log_time_ns / 1e9, [(p.x, p.y) for p in line.points]))
    # once a second of sim time (from two points on); each from the start to the robot
    assert [t for t, _ in paths] == [1.0, 2.0, 3.0, 4.0, 5.0]
    for t_s, points in paths:
        assert points[0] == pytest.approx((0.1, 0.092))
        assert points[-1] == pytest.approx((0.1 + t_s / 0.05 * 0.012, 0.092))
        assert len(points) == round(t_s / 0.05) + 1


def test_a_long_trail_stays_bounded_and_keeps_its_start() -> None:
    trail = Trail(spacing_m=0.01, max_points=100)
    for i in range(10_000):
        trail.add(i * 0.005, 0.0)
    points = trail.points_m
    assert len(trail.points) == len(points)
    assert len(points) <= 101
    assert points[0] == (0.0, 0.0) and points[-1] == (9999 * 0.005, 0.0)
    steps = np.diff([x for x, _ in points[:-1]])
    assert steps.min() >= trail.spacing_m / 2 - 1e-9  # evenly thinned, no clumps


def test_topics_have_the_fields_of_design_section_3() -> None:
    design = {
        REFLECTANCE: {"front_left_us", "front_right_us", "side_left_us", "side_right_us"},
        MAGNETOMETER: {"x_uT", "y_uT", "z_uT"},
        ENCODERS: {"left", "right", "left_total", "right_total"},
        CONTROL_STATE: {
            "operation",
            "action_index",
            "action_code",
            "decision",
            "duty_left",
            "duty_right",
            "dir_left",
            "dir_right",
        },
        TRUTH_POSE: {"x_m", "y_m", "theta_rad", "cell"},
        CAMERA_POSE: {"x_m", "y_m", "theta_rad", "cell"},
        LINK: {"direction", "kind"},
        EVENTS: {"type", "detail"},
        MAZE: {"width", "height", "h_walls", "v_walls", "cell_m"},
    }
    for topic, fields in design.items():
        assert TOPICS[topic].message_encoding == "json", topic
        assert fields <= set(TOPICS[topic].required), topic
        assert "t_s" in TOPICS[topic].fields  # every message may carry its time, readable
    off = {f"{n}_off_us" for n in ("front_left", "front_right", "side_left", "side_right")}
    assert off <= set(TOPICS[REFLECTANCE].fields) - set(TOPICS[REFLECTANCE].required)


# --------------------------------------------------------------------------- round trips


def test_what_is_written_loads_back_the_same(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    n = 50
    record_sample_run(path, n)
    log = load_log(path)
    t_s = np.arange(n) * 0.05
    refl = log[REFLECTANCE]
    np.testing.assert_allclose(refl.index.to_numpy(), t_s)
    frames = [frame(i, off=i % 2 == 1) for i in range(n)]
    assert refl["front_left_us"].tolist() == [f.td_us[0] for f in frames]
    assert refl["side_right_us"].tolist() == [f.td_us[3] for f in frames]
    assert refl["front_left_off_us"].isna().tolist() == [i % 2 == 0 for i in range(n)]
    mag = log[MAGNETOMETER]
    assert mag["y_uT"].tolist() == [-310.25] * n
    assert mag["z_uT"].tolist() == [f.mag_uT[2] for f in frames]
    enc = log[ENCODERS]
    assert enc["left"].tolist() == [i % 15 for i in range(n)]
    assert enc["right_total"].tolist() == [2 * i for i in range(n)]
    state = log[CONTROL_STATE]
    assert state["decision"].iloc[:3].tolist() == ["KD", "TL", "TR"]
    assert state["decision"].isna().tolist() == [i % 4 == 3 for i in range(n)]
    assert state["duty_right"].unique().tolist() == [50]
    assert state["action_index"].tolist() == list(range(n))
    pose = log[TRUTH_POSE]
    assert list(pose.columns) == ["x_m", "y_m", "theta_rad", "cell_x", "cell_y"]
    np.testing.assert_allclose(pose["theta_rad"], math.pi / 2 - np.arange(n) * 1e-2)
    assert len(log[CAMERA_POSE]) == n and len(log[TF]) == n
    link = log[LINK]
    assert link["payload_actions"].tolist() == [[0, 1, 4], None]  # one column per field
    assert link["payload"].tolist() == [None, "P?"]  # raw text stays in the column
    assert log[EVENTS]["type"].tolist() == ["border_detected"]


@settings(max_examples=15, deadline=None)
@given(closed_mazes(max_side=8))
def test_the_maze_layout_round_trips(maze: Maze) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "maze.mcap"
        with Recorder(path, META) as rec:
            rec.write_maze(maze)
        row = load_log(path, [MAZE])[MAZE].iloc[0]
    back = Maze(
        int(row["width"]),
        int(row["height"]),
        np.array(row["h_walls"], dtype=bool).reshape(maze.height + 1, maze.width),
        np.array(row["v_walls"], dtype=bool).reshape(maze.height, maze.width + 1),
    )
    assert np.array_equal(back.h_walls, maze.h_walls)
    assert np.array_equal(back.v_walls, maze.v_walls)
    assert row["cell_m"] == CELL_M
    assert row["start"] == (None if maze.start is None else list(maze.start))
    assert row["goals"] == [list(g) for g in maze.goals]


def test_the_scene_draws_one_cube_per_partition_and_per_post(tmp_path: Path) -> None:
    path = tmp_path / "scene.mcap"
    maze = Maze.empty(3, 2)
    with Recorder(path, META) as rec:
        rec.write_maze(maze)
    cubes = load_log(path, [SCENE_MAZE])[SCENE_MAZE]
    assert set(cubes["primitive"]) == {"cube"} and set(cubes["frame_id"]) == {"maze"}
    partitions = cubes[cubes["entity_id"] == "maze/partitions"]
    assert len(partitions) == sum(b.wall for b in maze.borders()) == 10
    assert (cubes["entity_id"] == "maze/posts").sum() == 4 * 3
    south_west = partitions.iloc[0]  # south border of cell (0, 0)
    assert (south_west["x_m"], south_west["y_m"]) == pytest.approx((CELL_M / 2, 0.0))
    assert south_west["size_x_m"] == pytest.approx(CELL_M - POST_M)
    assert not any(cubes[c].dtype == object for c in cubes if c.endswith("_m"))


def test_numpy_values_are_written_as_plain_json(tmp_path: Path) -> None:
    path = tmp_path / "numpy.mcap"
    with Recorder(path, META) as rec:
        rec.write(MAGNETOMETER, 0, {"x_uT": np.float64(1.5), "y_uT": np.float32(-2.0), "z_uT": 0})
        rec.write(
            TRUTH_POSE, 0, {"x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0, "cell": np.array([2, 3])}
        )
    log = load_log(path)
    assert log[MAGNETOMETER].iloc[0].tolist() == [1.5, -2.0, 0.0]
    assert log[TRUTH_POSE][["cell_x", "cell_y"]].iloc[0].tolist() == [2, 3]


def test_metadata_holds_config_seed_version_and_commit(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with Recorder(path, META):
        pass
    record = read_metadata(path)[METADATA_NAME]
    assert record["config"] == META["config"]
    assert record["seed"] == "7"
    assert record["version"] == __version__
    assert record.get("git_commit") == git_commit()


def test_git_commit_is_a_sha_or_none_and_never_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    git_commit.cache_clear()
    commit = git_commit()
    assert commit is None or re.fullmatch(r"[0-9a-f]{40}", commit)
    git_commit.cache_clear()
    monkeypatch.setenv("PATH", "")  # no git at all
    assert git_commit() is None
    git_commit.cache_clear()


# --------------------------------------------------------------------------- misuse


def test_misuse_names_the_bad_value(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="'seed' must be a string, got 7"):
        Recorder(tmp_path / "a.mcap", {"seed": 7})  # type: ignore[dict-item]
    with pytest.raises(LogError, match="no/such/dir"):
        Recorder(tmp_path / "no" / "such" / "dir" / "a.mcap", META)
    rec = Recorder(tmp_path / "b.mcap", META)
    with pytest.raises(ValueError, match="'/sensors/sonar'"):
        rec.write("/sensors/sonar", 0, {})
    with pytest.raises(ValueError, match="-5 ns"):
        rec.write(EVENTS, -5, {"type": "x", "detail": ""})
    with pytest.raises(ValueError, match="'/odometry'"):
        rec.write_pose(0, Pose(0, 0, 0), (0, 0), topic="/odometry")
    with pytest.raises(TypeError, match=r"'/events'.*\{1, 2\} of type set"):
        rec.write(EVENTS, 0, {"type": "x", "detail": {1, 2}})
    rec.close()
    rec.close()  # twice is harmless
    with pytest.raises(ValueError, match="closed"):
        rec.write_event(0, "late")


# --------------------------------------------------------------------------- staying readable


def test_the_file_is_flushed_within_the_flush_interval(tmp_path: Path) -> None:
    path = tmp_path / "open.mcap"
    rec = Recorder(path, META, flush_interval_s=0.05)
    for i in range(10):
        rec.write_event(i, "tick")
    time.sleep(0.1)
    rec.write_event(10, "tick")  # the first write after the interval flushes everything
    assert len(load_log(path)[EVENTS]) == 11  # read while the recorder is still open
    rec.close()


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_close_the_log_and_restore_the_handlers(
    tmp_path: Path, signum: int, status: int
) -> None:
    path = tmp_path / "signalled.mcap"
    before = signal.getsignal(signum)
    rec = Recorder(path, META)
    with pytest.raises(RunInterrupted) as caught, install_signal_close(rec):
        rec.write_event(0, "start")
        os.kill(os.getpid(), signum)
        time.sleep(1)  # the handler runs before this returns
    assert caught.value.signum == signum and caught.value.code == status
    assert rec.closed
    assert signal.getsignal(signum) is before
    reader = LogReader(path)
    assert sum(isinstance(r, RawMessage) for r in reader.records()) == 2  # /events, /events/log
    assert reader.truncated is False  # finished: summary and footer written


def test_a_signal_inside_a_write_waits_for_the_record_to_be_whole(tmp_path: Path) -> None:
    path = tmp_path / "deferred.mcap"
    rec = Recorder(path, META)
    log = rec._register(EVENTS).base.log

    def interrupted(*args: Any) -> None:
        """The channel's writer, as if SIGTERM arrived inside it."""
        rec._on_signal(signal.SIGTERM)
        assert not rec.closed
        log(*args)

    rec._logs[EVENTS] = interrupted
    with pytest.raises(SystemExit):
        rec.write_event(5, "interrupted")
    assert rec.closed
    events = load_log(path)[EVENTS]
    assert events["type"].tolist() == ["interrupted"]


def test_the_last_poses_are_drawn_when_the_log_closes(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with Recorder(path, META) as rec:
        for i in range(30):  # 1.45 s: one trail at 1 s, the rest at the close
            rec.write_pose(i * 50_000_000, Pose(0.1 + i * 0.012, 0.092, 0.0), (0, 0))
    trail = load_log(path, [SCENE_TRAIL])[SCENE_TRAIL]
    assert trail.index.tolist() == [1.0, 1.45]
    assert trail["points"].tolist() == [21, 30]


def _messages(path: Path) -> dict[str, list[bytes]]:
    from mcap.reader import make_reader

    found: dict[str, list[bytes]] = {}
    with open(path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            found.setdefault(channel.topic, []).append(message.data)
    return found


@settings(max_examples=60, deadline=None)
@given(
    td=st.lists(st.integers(0, 2000), min_size=4, max_size=4),
    off=st.none() | st.lists(st.integers(0, 2000), min_size=4, max_size=4),
    mag=st.lists(
        st.floats(allow_nan=True, allow_infinity=True) | st.integers(-800, 800),
        min_size=3,
        max_size=3,
    ),
    pose=st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=3),  # /tf needs a finite one
    decision=st.none() | st.text(max_size=12),
    t_ns=st.integers(0, 10**13),
)
def test_the_per_tick_messages_are_the_json_encoders_bytes(
    td: list[int],
    off: list[int] | None,
    mag: list[float],
    pose: list[float],
    decision: str | None,
    t_ns: int,
) -> None:
    """The sensor, control-state and pose messages are written without json; byte for byte
    they are what json.dumps (compact) gives for the same values, of any type."""
    frame = SensorFrame(
        t_s=t_ns / 1e9,
        td_us=(td[0], td[1], td[2], np.int64(td[3])),  # type: ignore[arg-type]
        mag_uT=(mag[0], mag[1], mag[2]),
        enc_left=3,
        enc_right=np.int32(4),  # type: ignore[arg-type]
        td_off_us=None if off is None else (off[0], off[1], off[2], off[3]),
    )
    cmd = MotorCommand(90, 80, 1, 0, stop_sum_at=12)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.mcap"
        with Recorder(path, META) as rec:
            rec.write_frame(t_ns, frame, (1, 2))
            rec.write_control_state(t_ns, "forward", 2, -1, decision, cmd)
            rec.write_pose(t_ns, Pose(pose[0], pose[1], pose[2]), (3, 4))
        got = _messages(path)
        # write_tick: the same messages (/tf too), in one call
        with Recorder(path, META) as rec:
            rec.write_tick(
                t_ns, frame, (1, 2), "forward", 2, -1, decision, cmd,
                Pose(pose[0], pose[1], pose[2]), (3, 4),
            )  # fmt: skip
        assert _messages(path) == got
        assert len(got[TF]) == 1

    def dumps(payload: dict[str, Any]) -> bytes:
        return json.dumps(payload, separators=(",", ":"), default=lambda v: v.tolist()).encode()

    t_s = t_ns / 1e9
    names = ("front_left", "front_right", "side_left", "side_right")
    reflectance: dict[str, Any] = {
        "t_s": t_s,
        **{f"{n}_us": v for n, v in zip(names, td, strict=True)},
    }
    if off is not None:
        reflectance.update({f"{n}_off_us": v for n, v in zip(names, off, strict=True)})
    assert got[REFLECTANCE] == [dumps(reflectance)]
    assert got[MAGNETOMETER] == [
        dumps({"t_s": t_s, "x_uT": mag[0], "y_uT": mag[1], "z_uT": mag[2]})
    ]
    assert got[ENCODERS] == [
        dumps({"t_s": t_s, "left": 1, "right": 2, "left_total": 3, "right_total": 4})
    ]
    state = {
        "t_s": t_s, "operation": "forward", "action_index": 2, "action_code": -1,
        "decision": decision, "duty_left": 90, "duty_right": 80, "dir_left": 1, "dir_right": 0,
        "stop_left_at": cmd.stop_left_at, "stop_right_at": cmd.stop_right_at, "stop_sum_at": 12,
    }  # fmt: skip
    assert got[CONTROL_STATE] == [dumps(state)]
    assert got[TRUTH_POSE] == [
        dumps({"t_s": t_s, "x_m": pose[0], "y_m": pose[1], "theta_rad": pose[2], "cell": [3, 4]})
    ]


def _stamped_pose_bytes(message: str, log_time_ns: int, pose: list[float]) -> tuple[Any, Any]:
    """foxglove-sdk's encoding of a stamped pose message, and the C kernel's call for it."""
    from mazebot_lab.logs import scene
    from mazebot_lab.sim import _kernels

    if message == "frame_transform":
        return (
            lambda: scene.frame_transform(log_time_ns, Pose(*pose)).encode(),
            lambda: _kernels.frame_transform(log_time_ns, "maze", "robot", *pose),
        )
    return (
        lambda: scene.pose_in_frame(log_time_ns, Pose(*pose)).encode(),
        lambda: _kernels.pose_in_frame(log_time_ns, "maze", *pose),
    )


@pytest.mark.parametrize("message", ["frame_transform", "pose_in_frame"])
@settings(max_examples=300, deadline=None)
@given(
    log_time_ns=st.integers(0, (2**32 - 1) * 10**9 + 999_999_999),
    pose=st.lists(
        st.sampled_from([0.0, -0.0, 1e-300, math.pi, math.inf]) | st.floats(),
        min_size=3,
        max_size=3,
    ),
)
def test_the_compiled_poses_are_foxglove_s_bytes(
    message: str, log_time_ns: int, pose: list[float]
) -> None:
    """``/tf``'s protobuf and the camera's ``PoseInFrame``, written in C
    (``_kernels.frame_transform``, ``_kernels.pose_in_frame``), are what foxglove-sdk encodes
    for the same pose; zeros are left out as it leaves them out."""
    sdk, compiled = _stamped_pose_bytes(message, log_time_ns, pose)
    try:
        want = sdk()
    except ValueError:  # an infinite angle
        with pytest.raises(ValueError, match="math domain error"):
            compiled()
        return
    assert compiled() == want


@settings(max_examples=200, deadline=None)
@given(
    log_time_ns=st.integers(0, (2**32 - 1) * 10**9 + 999_999_999),
    points=st.lists(
        st.tuples(
            st.sampled_from([0.0, -0.0, 1e-300]) | st.floats(),
            st.sampled_from([0.0, -0.0, 2.5]) | st.floats(),
        ),
        max_size=12,
    )
    | st.integers(100, 1100).map(lambda n: [(0.01 * i, 0.5 - 0.001 * i) for i in range(n)]),
    z=st.sampled_from([TRAIL_Z_M, 0.0]),
)
def test_the_compiled_trail_is_foxglove_s_bytes(
    log_time_ns: int, points: list[tuple[float, float]], z: float
) -> None:
    """The trail's ``SceneUpdate``, written in C (``_kernels.line_strip_scene``), is what
    foxglove-sdk encodes for ``scene.trail_scene`` of the same points, short trails and
    long ones (lengths of two and three bytes) alike."""
    from foxglove.messages import Point3

    from mazebot_lab.logs import scene
    from mazebot_lab.sim import _kernels

    line = [Point3(x=x, y=y, z=0.0) for x, y in points]
    want = scene.trail_scene(line, log_time_ns, z).encode()
    got = _kernels.line_strip_scene(
        log_time_ns, "maze", scene.TRAIL_ENTITY, points, z, scene.TRAIL_THICKNESS_M,
        *scene.TRAIL_RGBA,
    )  # fmt: skip
    assert got == want


def test_a_transform_after_2106_is_refused_as_foxglove_refuses_it() -> None:
    from mazebot_lab.logs import scene
    from mazebot_lab.sim import _kernels

    late_ns = 2**32 * 10**9
    with pytest.raises(OverflowError):
        scene.frame_transform(late_ns, Pose(0.0, 0.0, 0.0)).encode()
    with pytest.raises(OverflowError, match=f"{late_ns} ns"):
        _kernels.frame_transform(late_ns, "maze", "robot", 0.0, 0.0, 0.0)
    with pytest.raises(OverflowError):
        scene.pose_in_frame(late_ns, Pose(0.0, 0.0, 0.0)).encode()
    with pytest.raises(OverflowError, match=f"{late_ns} ns"):
        _kernels.pose_in_frame(late_ns, "maze", 0.0, 0.0, 0.0)


_JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8)
    | st.builds(np.int64, st.integers(-(2**40), 2**40))
    | st.builds(np.float32, st.floats(-1e6, 1e6, width=32)),
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.tuples(inner, inner)
        | st.dictionaries(st.text(max_size=4), inner, max_size=3)
        | st.dictionaries(st.integers(-5, 5) | st.booleans() | st.none(), inner, max_size=2)
    ),
    max_leaves=10,
)


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.text(max_size=10), _JSON_VALUES, max_size=6))
def test_compiled_messages_are_the_json_encoders_bytes(message: dict[str, Any]) -> None:
    """``_kernels.json_object`` (every per-tick message, /link and /events) writes what the
    recorder's json encoder writes, for values of any kind."""
    from mazebot_lab.logs import recorder

    keys = recorder._keys(*message)
    got = recorder._json(tuple(message.values()), keys) if message else b"{}"
    assert got == recorder._JSON.encode(message).encode()


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_a_log_s_chunks_are_compressed_as_asked_and_read_the_same(
    tmp_path: Path, compression: str
) -> None:
    from mcap.reader import make_reader

    path = tmp_path / "run.mcap"
    with Recorder(path, META, compression=compression) as rec:
        for i in range(200):
            rec.write_pose(i * 50_000_000, Pose(0.1 + i * 0.012, 0.092, 0.0), (0, 0))
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    assert {c.compression for c in summary.chunk_indexes} == {
        "" if compression == "none" else compression
    }
    poses = load_log(path, [TRUTH_POSE])[TRUTH_POSE]
    assert len(poses) == 200 and poses["x_m"].iloc[-1] == pytest.approx(0.1 + 199 * 0.012)


def test_an_unknown_log_compression_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(LogError, match="'gzip' is not one of lz4, zstd, none"):
        Recorder(tmp_path / "run.mcap", META, compression="gzip")
    assert not (tmp_path / "run.mcap").exists()


class _Operation(enum.StrEnum):
    EXIT_CELL = "exit_cell"


@pytest.mark.parametrize(
    "value",
    [
        0, -1, 9, 10, -10, 2**63 - 1, -(2**63), 2**63, -(2**63) - 1, 10**30,
        "", " ", "~", "plain text", '"', "\\", "\x7f", "\x1f", "\n", "é", "a\u2028b",
        _Operation.EXIT_CELL, True, False, None,
        0.0, -0.0, 0.1, 1e16, 1e-5, 123456789.125, 5e-324,
    ],
)  # fmt: skip
def test_compiled_numbers_and_strings_at_their_edges_are_the_json_encoders(value: Any) -> None:
    """The compiled writer's own integer digits, its plain-ASCII strings and the float text
    it keeps from one value to the next give the encoder's bytes, either side of each edge
    (the largest and smallest 64-bit integers, the printable ASCII range, -0.0 after 0.0)."""
    from mazebot_lab.logs import recorder

    keys = recorder._keys("a", "b", "c")
    for values in ((value, value, 1.5), (1.5, value, value), (0.0, -0.0, value)):
        want = recorder._JSON.encode(dict(zip("abc", values, strict=True))).encode()
        assert recorder._json(values, keys) == want


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["host_to_robot", "robot_to_host"]),
            link_messages,
            st.none() | st.integers(0, 255),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_a_link_message_is_logged_as_its_payload_would_be(
    sent: list[tuple[str, Any, int | None]],
) -> None:
    """``write_link_message`` writes the bytes ``write_link`` writes for the message's
    ``to_payload`` (and the frame's ``frame_seq`` after its fields), message for message: an
    ``Ack``'s own ``seq`` stays beside the frame's."""
    from mazebot_lab.link.messages import to_payload

    with tempfile.TemporaryDirectory() as tmp:
        logs = {}
        for how in ("payload", "message"):
            path = Path(tmp) / f"{how}.mcap"
            with Recorder(path, META) as rec:
                for i, (direction, message, seq) in enumerate(sent):
                    t_ns = 50_000_000 * i
                    if how == "message":
                        rec.write_link_message(t_ns, direction, message, seq)
                        continue
                    payload = to_payload(message)
                    if seq is not None:
                        assert "frame_seq" not in payload
                        payload = {**payload, "frame_seq": seq}
                    rec.write_link(t_ns, direction, message.kind, payload)
            logs[how] = _messages(path)[LINK]
    assert logs["message"] == logs["payload"] and len(logs["message"]) == len(sent)


class _Kept:
    """A sink that keeps what it is given."""

    def __init__(self) -> None:
        self.messages: list[tuple[str, int, bytes]] = []

    def publish(self, topic: str, log_time_ns: int, data: bytes) -> None:
        self.messages.append((topic, log_time_ns, data))


@settings(max_examples=40, deadline=None)
@given(
    poses=st.lists(
        st.tuples(
            st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
            st.sampled_from([TRUTH_POSE, CAMERA_POSE]),
            st.booleans(),
        ),
        min_size=1,
        max_size=5,
    )
)
def test_a_pose_in_one_call_is_the_messages_written_one_by_one(
    poses: list[tuple[list[float], str, bool]],
) -> None:
    """``write_pose`` without a sink hands its messages (the pose, the camera's PoseInFrame,
    /tf) to their channels in one call; with a sink it writes them one at a time, as the
    sink gets them: the same log, and the sink gets each message as logged."""
    with tempfile.TemporaryDirectory() as tmp:
        logs, sink = [], _Kept()
        for with_sink in (False, True):
            path = Path(tmp) / f"{with_sink}.mcap"
            with Recorder(path, META, epoch_ns=10**18, sink=sink if with_sink else None) as rec:
                for i, (xyt, topic, transform) in enumerate(poses):
                    rec.write_pose(i * 50_000_000, Pose(*xyt), (i, 2 * i), topic, transform)
                count = rec.message_count
            logs.append(_messages(path))
        assert logs[0] == logs[1]
        assert count == sum(len(v) for k, v in logs[1].items() if k != SCENE_TRAIL)
        assert sorted((t, d) for t, _, d in sink.messages) == sorted(
            (k, d) for k, v in logs[1].items() for d in v
        )


@pytest.mark.parametrize("topic", [TRUTH_POSE, CAMERA_POSE])
def test_a_pose_at_a_negative_time_or_to_a_closed_log_is_refused_by_name(
    tmp_path: Path, topic: str
) -> None:
    """A pose is refused as any message is (the time named, or the closed log), before its
    protobuf stamps would refuse the time in their own words."""
    rec = Recorder(tmp_path / "run.mcap", META, epoch_ns=0)
    with pytest.raises(ValueError, match=f"sim time -5 ns on '{topic}' is negative"):
        rec.write_pose(-5, Pose(0.1, 0.2, 0.3), (0, 0), topic)
    rec.close()
    with pytest.raises(ValueError, match=f"is closed; cannot write '{topic}'"):
        rec.write_pose(5, Pose(0.1, 0.2, 0.3), (0, 0), topic)
