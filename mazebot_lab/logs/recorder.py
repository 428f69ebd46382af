"""The recorder: writes a run's MCAP log (mazebot_lab's JSON topics and Foxglove's protobuf
ones, see ``topics.py``; log time = the log's epoch + sim time).

A log must survive the process being killed: chunks are small (64 KiB) and the file is
flushed to the OS at least every ``flush_interval_s`` of wall time, so a SIGKILL loses
about the last second; ``python -m mazebot_lab.logs recover`` makes the rest a valid file.
SIGINT and SIGTERM close the file properly (``install_signal_close``).

The file is written by foxglove-sdk's MCAP writer (Rust, with its own context per log, so
nothing else logs into it): handing it a message costs under a microsecond (0.66 us with lz4
in a tight loop), a fraction of the pure-Python ``mcap`` writer's cost. Each channel numbers
its own messages from 1.
Chunks are compressed with lz4 unless the config says otherwise (``backend.log_compression``):
zstd's logs are about a fifth smaller, and compressing them cost a uk2019f run about 15 us a
control tick more, a fifth of its recording.
"""

from __future__ import annotations

import functools
import json
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime, timedelta
from operator import attrgetter
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any, Protocol

import foxglove
import numpy as np
from foxglove.mcap import MCAPCompression, MCAPWriteOptions

from mazebot_lab import __version__
from mazebot_lab.errors import RunInterrupted
from mazebot_lab.frozen import field_names
from mazebot_lab.geometry import CELL_M, Cell, Pose
from mazebot_lab.logs import scene
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.topics import (
    CAMERA_CALIBRATION,
    CAMERA_IMAGE,
    CAMERA_POSE,
    CAMERA_POSE_IN_FRAME,
    CONTROL_STATE,
    ENCODERS,
    EVENT_LOG,
    EVENTS,
    LINK,
    MAGNETOMETER,
    MAZE,
    MAZE_FRAME,
    META_GIT_COMMIT,
    META_LOG_EPOCH_NS,
    META_VERSION,
    METADATA_NAME,
    PROTOBUF,
    REFLECTANCE,
    ROBOT_FRAME,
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
from mazebot_lab.sim import _kernels

_POSE_TOPICS = (TRUTH_POSE, CAMERA_POSE)
_PROTOBUF_TOPICS = frozenset(t.name for t in TOPICS.values() if t.message_encoding == PROTOBUF)
TRAIL_EVERY_NS = 1_000_000_000  # the trail is drawn anew once a second of sim time
# backend.log_compression's choices: lz4 writes fast, zstd small
_COMPRESSION = {"lz4": MCAPCompression.Lz4, "zstd": MCAPCompression.Zstd, "none": None}


class FoxgloveMessage(Protocol):
    """A foxglove-sdk message (``foxglove.messages``): it encodes itself."""

    def encode(self) -> bytes: ...


class MessageSink(Protocol):
    """Something that gets every message as it is recorded (the live server)."""

    def publish(self, topic: str, log_time_ns: int, data: bytes) -> None: ...


@functools.cache
def git_commit() -> str | None:
    """The commit of the mazebot_lab checkout this package runs from, or None (never fails)."""
    package_dir = Path(__file__).resolve().parents[1]
    try:
        top = subprocess.run(
            ["git", "rev-parse", "--show-toplevel", "HEAD"],
            cwd=package_dir,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    lines = top.stdout.split()
    if top.returncode != 0 or len(lines) != 2:
        return None
    # An installed package may sit inside some other repository (a venv in a checkout):
    # only a checkout that holds this very package tells its version.
    if Path(lines[0]).resolve() / package_dir.name != package_dir:
        return None
    return lines[1]


def epoch_ns(iso_date: str) -> int:
    """A log epoch given as an ISO 8601 date and time with its zone, in ns since 1970."""
    try:
        when = datetime.fromisoformat(iso_date)
    except ValueError:
        when = None
    if when is None or when.tzinfo is None:
        raise LogError(
            f"backend.log_epoch={iso_date!r} is not an ISO 8601 date and time with its zone "
            "(e.g. 2026-01-01T00:00:00Z)"
        )
    seconds = (when - datetime(1970, 1, 1, tzinfo=UTC)) // timedelta(microseconds=1)
    if seconds < 0:
        raise LogError(f"backend.log_epoch={iso_date!r} is before 1970")
    return seconds * 1000


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists (json calls this only for
    types it does not know, so plain payloads pay nothing)."""
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    raise TypeError(f"{value!r} of type {type(value).__name__} is not JSON serializable")


# One encoder for every message: json.dumps with options would build a new one each call.
_JSON = json.JSONEncoder(separators=(",", ":"), default=_plain)
_ENCODE_STR = json.encoder.encode_basestring_ascii  # what _JSON writes a str with


def _keys(*names: str) -> tuple[str, ...]:
    """The text before each value of a message with these fields: '{"a":', ',"b":', ..."""
    return tuple(("{" if i == 0 else ",") + json.dumps(n) + ":" for i, n in enumerate(names))


# The per-tick messages' fields, in the order they are written.
_SENSORS = ("front_left", "front_right", "side_left", "side_right")
_REFLECTANCE_KEYS = _keys("t_s", *(f"{n}_us" for n in _SENSORS))
_REFLECTANCE_OFF_KEYS = _REFLECTANCE_KEYS + _keys("", *(f"{n}_off_us" for n in _SENSORS))[1:]
_MAGNETOMETER_KEYS = _keys("t_s", "x_uT", "y_uT", "z_uT")
_ENCODERS_KEYS = _keys("t_s", "left", "right", "left_total", "right_total")
_CONTROL_STATE_KEYS = _keys(
    "t_s", "operation", "action_index", "action_code", "decision", "duty_left", "duty_right",
    "dir_left", "dir_right", "stop_left_at", "stop_right_at", "stop_sum_at",
)  # fmt: skip
_POSE_KEYS = _keys("t_s", "x_m", "y_m", "theta_rad", "cell")
_LINK_KEYS = _keys("t_s", "direction", "kind", "payload")
_LINK_HEAD_KEYS = _LINK_KEYS[:3]  # a message without a payload, or before it
_LINK_PAYLOAD = b',"payload":'
# write_tick's topics, in order, and their messages' keys (None: /tf, encoded already)
_TICK_TOPICS = (REFLECTANCE, MAGNETOMETER, ENCODERS, CONTROL_STATE, TRUTH_POSE, TF)
_TICK_KEYS = (
    _REFLECTANCE_KEYS, _MAGNETOMETER_KEYS, _ENCODERS_KEYS, _CONTROL_STATE_KEYS, _POSE_KEYS, None
)  # fmt: skip
_TICK_OFF_KEYS = (_REFLECTANCE_OFF_KEYS, *_TICK_KEYS[1:])
_EVENT_KEYS = _keys("t_s", "type", "detail")


def _frame_values(
    t_s: float, frame: SensorFrame, enc_since_reset: tuple[int, int]
) -> tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...]]:
    """The values of a frame's reflectance, magnetometer and encoders messages."""
    td = frame.td_us
    reflectance = (t_s, *td) if frame.td_off_us is None else (t_s, *td, *frame.td_off_us)
    encoders = (t_s, enc_since_reset[0], enc_since_reset[1], frame.enc_left, frame.enc_right)
    return reflectance, (t_s, *frame.mag_uT), encoders


def _control_values(
    t_s: float,
    operation: str,
    action_index: int,
    action_code: int,
    decision: str | None,
    c: MotorCommand,
) -> tuple[Any, ...]:
    """The values of a ``/control/state`` message."""
    return (
        t_s, operation, action_index, action_code, decision, c.duty_left, c.duty_right,
        c.dir_left, c.dir_right, c.stop_left_at, c.stop_right_at, c.stop_sum_at,
    )  # fmt: skip


@functools.cache
def _fields_of(
    cls: type, with_frame_seq: bool
) -> tuple[Callable[[Any], tuple[Any, ...]], tuple[str, ...]]:
    """A link message class's field values as a tuple (``attrgetter``, in C) and the keys
    of its payload, with ``"frame_seq"`` after them if ``with_frame_seq``."""
    names = field_names(cls)
    get: Callable[[Any], Any]
    if len(names) > 1:
        get = attrgetter(*names)
    elif names:
        one = attrgetter(names[0])
        get = lambda message: (one(message),)  # noqa: E731
    else:
        get = lambda message: ()  # noqa: E731
    return get, _keys(*names, "frame_seq") if with_frame_seq else _keys(*names)


def _json(values: tuple[Any, ...], keys: tuple[str, ...]) -> bytes:
    """The message with these fields and values, the bytes ``_JSON`` writes for it (in C:
    ``_kernels.json_object``; anything but numbers, strings, None and lists of them goes to
    ``_JSON`` itself)."""
    return _kernels.json_object(keys, values, _ENCODE_STR, _JSON.encode)


class Recorder:
    """Writes one run's log; a context manager that finishes the file on exit.

    ``metadata`` (string values: the composed config as YAML, the seed, ...) goes into the
    ``mazebot_lab`` metadata record with the package version, the git commit when known and
    the epoch. Every time given to the recorder is sim time in ns; a record's log time is
    ``epoch_ns`` plus that. ``sink`` (the live server) gets each message as it is written.
    """

    def __init__(
        self,
        path: Path,
        metadata: Mapping[str, str],
        chunk_size: int = 64 * 1024,
        flush_interval_s: float = 1.0,
        epoch_ns: int = 0,
        sink: MessageSink | None = None,
        compression: str = "lz4",
    ) -> None:
        for key, value in metadata.items():
            if not isinstance(value, str):
                raise TypeError(f"metadata {key!r} must be a string, got {value!r}")
        if epoch_ns < 0:
            raise ValueError(f"log epoch {epoch_ns} ns is before 1970")
        self.path = Path(path)
        self.flush_interval_s = flush_interval_s
        self.epoch_ns = epoch_ns
        self._sink = sink
        self._context = foxglove.Context()
        if compression not in _COMPRESSION:
            raise LogError(
                f"log compression {compression!r} is not one of {', '.join(_COMPRESSION)}"
            )
        options = MCAPWriteOptions(
            chunk_size=chunk_size, compression=_COMPRESSION[compression], compression_threads=0
        )
        try:
            self._writer = foxglove.open_mcap(
                self.path, allow_overwrite=True, context=self._context, writer_options=options
            )
        except OSError as e:
            raise LogError(f"cannot create log {str(self.path)!r}: {e.strerror or e}") from None
        record = {META_VERSION: __version__, META_LOG_EPOCH_NS: str(epoch_ns)}
        commit = git_commit()
        if commit is not None:
            record[META_GIT_COMMIT] = commit
        record.update(metadata)
        self._writer.write_metadata(METADATA_NAME, record)
        # The metadata is on disk before the first message.
        self._writer.flush()
        self._channels: dict[str, foxglove.Channel] = {}
        # each channel's foxglove-sdk core, which logs bytes as Channel.log does for bytes
        # (without its checks of the message's type, a microsecond a message)
        self._logs: dict[str, Any] = {}
        self._next_flush_s = time.monotonic() + flush_interval_s
        self._closed = False
        # A signal that arrives inside the writer is acted on when the writer is done with
        # the record: closing the file half way through one would corrupt its last chunk.
        self._busy = False
        self._pending_signal: int | None = None
        self.message_count = 0
        self._trail = Trail()
        self._trail_due_ns = 0
        self._trail_pending_ns: int | None = None  # a pose not yet drawn in the trail
        self._tick_logs: tuple[Any, ...] | None = None  # write_tick's channels
        self._pose_logs: dict[tuple[str, ...], tuple[Any, ...]] = {}  # write_pose's

    # ------------------------------------------------------------------ lifetime

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Finish the file (summary and indexes) and close it. Closing twice is harmless."""
        if self._closed:
            return
        if self._trail_pending_ns is not None:  # the trail up to the last pose
            self._write_trail(self._trail_pending_ns)
        self._busy = True
        try:
            self._writer.close()
            for channel in self._channels.values():
                channel.close()
            self._closed = True
        finally:
            self._busy = False

    def _on_signal(self, signum: int) -> None:
        if self._busy:
            self._pending_signal = signum
            return
        self._close_for_signal(signum)

    def _close_for_signal(self, signum: int) -> None:
        self._pending_signal = None
        self.close()
        raise RunInterrupted(signum)

    # ------------------------------------------------------------------ messages

    def write(self, topic: str, t_ns: int, payload: Mapping[str, Any]) -> None:
        """Record one message on a JSON topic of the table in ``topics.py``; sim time in ns."""
        if topic in _PROTOBUF_TOPICS:
            raise ValueError(f"{topic!r} is a Foxglove topic: write it with write_foxglove")
        try:
            data = _JSON.encode(payload).encode()
        except TypeError as e:
            raise TypeError(f"message on {topic!r} cannot be JSON-encoded: {e}") from None
        self._write_bytes(topic, t_ns, data)

    def _write_json(
        self, topic: str, t_ns: int, values: tuple[Any, ...], keys: tuple[str, ...]
    ) -> None:
        try:
            data = _json(values, keys)
        except TypeError as e:
            raise TypeError(f"message on {topic!r} cannot be JSON-encoded: {e}") from None
        self._write_bytes(topic, t_ns, data)

    def write_foxglove(self, topic: str, t_ns: int, message: FoxgloveMessage) -> None:
        """Record a foxglove-sdk message on a Foxglove topic of ``topics.py``; sim time in ns."""
        if topic in TOPICS and topic not in _PROTOBUF_TOPICS:
            raise ValueError(f"{topic!r} is a JSON topic: write it with write")
        self._write_bytes(topic, t_ns, message.encode())

    def _check_writable(self, topic: str, t_ns: int) -> None:
        """Refuse a message to a closed log, or at a negative sim time."""
        if self._closed:
            raise ValueError(f"log {str(self.path)!r} is closed; cannot write {topic!r}")
        if t_ns < 0:
            raise ValueError(f"sim time {t_ns} ns on {topic!r} is negative")

    def _write_bytes(self, topic: str, t_ns: int, data: bytes) -> None:
        self._check_writable(topic, t_ns)
        log_time_ns = self.epoch_ns + t_ns
        self._busy = True
        try:
            self._log(topic)(data, log_time_ns)
            self.message_count += 1
            if self._sink is not None:
                self._sink.publish(topic, log_time_ns, data)
            self._flush_when_due()
        finally:
            self._busy = False
        if self._pending_signal is not None:
            self._close_for_signal(self._pending_signal)

    def _log(self, topic: str) -> Any:
        """The topic's channel's core ``log(data, log_time_ns)``, the channel made when new."""
        log = self._logs.get(topic)
        if log is None:
            log = self._logs[topic] = self._register(topic).base.log
        return log

    def _flush_when_due(self) -> None:
        now_s = time.monotonic()  # about 50 ns: cheap next to encoding the message
        if now_s >= self._next_flush_s:
            self._writer.flush()
            self._next_flush_s = now_s + self.flush_interval_s

    def _register(self, topic: str) -> foxglove.Channel:
        spec = TOPICS.get(topic)
        if spec is None:
            raise ValueError(f"unknown topic {topic!r}; the log's topics are {', '.join(TOPICS)}")
        schema = foxglove.Schema(
            name=spec.schema_name, encoding=spec.schema_encoding, data=spec.schema_bytes
        )
        channel = foxglove.Channel(
            topic, message_encoding=spec.message_encoding, schema=schema, context=self._context
        )
        self._channels[topic] = channel
        return channel

    # ------------------------------------------------------------------ typed helpers

    # The three sensor topics, the control state and the poses come every tick: their JSON
    # is written out directly, the same bytes ``_JSON`` gives (tests/test_logs_recorder.py),
    # at a quarter of its cost.

    def write_frame(self, t_ns: int, frame: SensorFrame, enc_since_reset: tuple[int, int]) -> None:
        """One sensor frame: reflectance (with the emitters-off values if read),
        magnetometer and encoders (pulses since the controller's last reset, and totals)."""
        reflectance, magnetometer, encoders = _frame_values(t_ns / 1e9, frame, enc_since_reset)
        keys = _REFLECTANCE_KEYS if frame.td_off_us is None else _REFLECTANCE_OFF_KEYS
        self._write_bytes(REFLECTANCE, t_ns, _json(reflectance, keys))
        self._write_bytes(MAGNETOMETER, t_ns, _json(magnetometer, _MAGNETOMETER_KEYS))
        self._write_bytes(ENCODERS, t_ns, _json(encoders, _ENCODERS_KEYS))

    def write_control_state(
        self,
        t_ns: int,
        operation: str,
        action_index: int,
        action_code: int,
        decision: str | None,
        command: MotorCommand,
    ) -> None:
        state = _control_values(t_ns / 1e9, operation, action_index, action_code, decision, command)
        self._write_bytes(CONTROL_STATE, t_ns, _json(state, _CONTROL_STATE_KEYS))

    def write_pose(
        self,
        t_ns: int,
        pose: Pose,
        cell: Cell,
        topic: str = TRUTH_POSE,
        transform: bool = True,
    ) -> None:
        """A pose in the maze frame on ``/truth/pose`` or ``/camera/pose`` (the camera's also
        as a ``foxglove.PoseInFrame``); with ``transform`` also the ``/tf`` maze -> robot
        that moves the robot in Foxglove. The true poses draw the trail."""
        if topic not in _POSE_TOPICS:
            raise ValueError(f"pose topic {topic!r} is not one of {', '.join(_POSE_TOPICS)}")
        one_call = self._sink is None and not self._closed and t_ns >= 0  # as a tick's
        if not one_call:
            self._check_writable(topic, t_ns)  # before the protobufs refuse the time
        topics, keys, values = self._pose_messages(t_ns, pose, cell, topic, transform)
        if one_call:
            logs = self._pose_logs.get(topics)
            if logs is None:
                logs = self._pose_logs[topics] = tuple(self._log(t) for t in topics)
            self._log_messages(logs, keys, values, t_ns, "a pose")
        else:  # one at a time, each through _write_bytes's checks (and to the sink)
            for each_topic, each_keys, value in zip(topics, keys, values, strict=True):
                data = value if each_keys is None else _json(value, each_keys)
                self._write_bytes(each_topic, t_ns, data)
        if topic == TRUTH_POSE:
            self._draw_trail(t_ns, pose)
        if self._pending_signal is not None:
            self._close_for_signal(self._pending_signal)

    def _pose_messages(
        self, t_ns: int, pose: Pose, cell: Cell, topic: str, transform: bool
    ) -> tuple[tuple[str, ...], tuple[tuple[str, ...] | None, ...], tuple[Any, ...]]:
        """write_pose's messages, in order: their topics, their JSON keys (None: encoded
        already) and their values. The pose; the camera's also as a PoseInFrame; with
        ``transform``, /tf (foxglove-sdk's bytes for scene.pose_in_frame and
        scene.frame_transform, in C)."""
        x_m, y_m, theta_rad = pose
        stamp_ns = self.epoch_ns + t_ns
        topics: tuple[str, ...] = (topic,)
        keys: tuple[tuple[str, ...] | None, ...] = (_POSE_KEYS,)
        values: tuple[Any, ...] = ((t_ns / 1e9, x_m, y_m, theta_rad, cell),)
        if topic == CAMERA_POSE:
            topics += (CAMERA_POSE_IN_FRAME,)
            keys += (None,)
            values += (_kernels.pose_in_frame(stamp_ns, MAZE_FRAME, x_m, y_m, theta_rad),)
        if transform:
            topics += (TF,)
            keys += (None,)
            values += (
                _kernels.frame_transform(stamp_ns, MAZE_FRAME, ROBOT_FRAME, x_m, y_m, theta_rad),
            )
        return topics, keys, values

    def _log_messages(
        self,
        logs: tuple[Any, ...],
        keys: tuple[tuple[str, ...] | None, ...],
        values: tuple[Any, ...],
        t_ns: int,
        what: str,
    ) -> None:
        """Messages of one time, each JSON-encoded with its keys (or bytes already, where
        its keys are None), handed to their channels (``logs``) in one C call
        (``_kernels.log_json``); then the flush when due. Only for a recorder open, without
        a sink, and a time not negative (``_write_bytes``'s checks)."""
        self._busy = True
        try:
            _kernels.log_json(logs, keys, values, self.epoch_ns + t_ns, _ENCODE_STR, _JSON.encode)
            self.message_count += len(logs)
            self._flush_when_due()
        except TypeError as e:
            raise TypeError(f"{what} at {t_ns / 1e9} s cannot be JSON-encoded: {e}") from None
        finally:
            self._busy = False

    def write_tick(
        self,
        t_ns: int,
        frame: SensorFrame,
        enc_since_reset: tuple[int, int],
        operation: str,
        action_index: int,
        action_code: int,
        decision: str | None,
        command: MotorCommand,
        pose: Pose,
        cell: Cell,
    ) -> None:
        """A tick's messages in one call: ``write_frame``, ``write_control_state`` and
        ``write_pose`` of the true pose (with ``/tf``), the same messages in the same order,
        encoded and handed to their channels in C (``_kernels.log_json``, and
        ``_kernels.frame_transform`` for ``/tf``)."""
        if self._sink is not None or self._closed or t_ns < 0:  # each message on its own
            self.write_frame(t_ns, frame, enc_since_reset)
            self.write_control_state(t_ns, operation, action_index, action_code, decision, command)
            self.write_pose(t_ns, pose, cell)
            return
        logs = self._tick_logs
        if logs is None:
            logs = self._tick_logs = tuple(self._log(topic) for topic in _TICK_TOPICS)
        t = t_ns / 1e9
        log_time_ns = self.epoch_ns + t_ns
        x_m, y_m, theta_rad = pose.x_m, pose.y_m, pose.theta_rad
        transform = _kernels.frame_transform(
            log_time_ns, MAZE_FRAME, ROBOT_FRAME, x_m, y_m, theta_rad
        )
        values = (
            *_frame_values(t, frame, enc_since_reset),
            _control_values(t, operation, action_index, action_code, decision, command),
            (t, x_m, y_m, theta_rad, cell),
            transform,
        )
        keys = _TICK_KEYS if frame.td_off_us is None else _TICK_OFF_KEYS
        self._log_messages(logs, keys, values, t_ns, "a message of the tick")
        self._draw_trail(t_ns, pose)
        if self._pending_signal is not None:
            self._close_for_signal(self._pending_signal)

    def _draw_trail(self, t_ns: int, pose: Pose) -> None:
        self._trail.add(pose.x_m, pose.y_m)
        self._trail_pending_ns = t_ns
        if t_ns >= self._trail_due_ns:
            self._write_trail(t_ns)

    def _write_trail(self, t_ns: int) -> None:
        points = self._trail.points_m
        if len(points) >= 2:  # scene.trail_scene(points, t, TRAIL_Z_M)'s bytes, in C
            update = _kernels.line_strip_scene(
                self.epoch_ns + t_ns, MAZE_FRAME, scene.TRAIL_ENTITY, points, TRAIL_Z_M,
                scene.TRAIL_THICKNESS_M, *scene.TRAIL_RGBA,
            )  # fmt: skip
            self._write_bytes(SCENE_TRAIL, t_ns, update)
        self._trail_due_ns = t_ns + TRAIL_EVERY_NS
        self._trail_pending_ns = None

    def write_camera_image(
        self,
        t_ns: int,
        data: bytes,
        size_px: tuple[int, int],
        matrix: Sequence[Sequence[float]],
        distortion: Sequence[float],
        image_format: str = "jpeg",
    ) -> None:
        """One overhead frame (compressed) on ``/camera/image`` and, at the same time, the
        lens it was taken with on ``/camera/calibration`` (so a seek finds both)."""
        stamp_ns = self.epoch_ns + t_ns
        calibration = scene.camera_calibration(stamp_ns, size_px, matrix, distortion)
        self.write_foxglove(CAMERA_CALIBRATION, t_ns, calibration)
        self.write_foxglove(
            CAMERA_IMAGE, t_ns, scene.compressed_image(stamp_ns, data, image_format)
        )

    def write_link(
        self,
        t_ns: int,
        direction: str,
        kind: str,
        payload: Mapping[str, Any] | str | None = None,
    ) -> None:
        """A message that crossed the link: ``host_to_robot`` or ``robot_to_host``."""
        if payload is None:
            self._write_json(LINK, t_ns, (t_ns / 1e9, direction, kind), _LINK_HEAD_KEYS)
        else:
            self._write_json(LINK, t_ns, (t_ns / 1e9, direction, kind, payload), _LINK_KEYS)

    def write_link_message(
        self, t_ns: int, direction: str, message: Any, frame_seq: int | None = None
    ) -> None:
        """``write_link`` of a link message (a dataclass with a ``kind``): its fields the
        payload, as ``link.messages.to_payload`` gives them, then ``frame_seq`` when given
        (the sequence number of the link frame that carried it; 0: a frame that wants no
        ack); the payload encoded from the message itself."""
        cls: type = type(message)
        get, keys = _fields_of(cls, frame_seq is not None)
        values = get(message) if frame_seq is None else (*get(message), frame_seq)
        t = t_ns / 1e9
        try:
            head = _kernels.json_object(
                _LINK_HEAD_KEYS, (t, direction, message.kind), _ENCODE_STR, _JSON.encode
            )
            payload = _json(values, keys) if keys else b"{}"  # Resume, Stop: no fields
        except TypeError as e:
            raise TypeError(f"message on {LINK!r} cannot be JSON-encoded: {e}") from None
        self._write_bytes(LINK, t_ns, head[:-1] + _LINK_PAYLOAD + payload + b"}")

    def write_event(self, t_ns: int, event_type: str, detail: str = "") -> None:
        """An event on ``/events`` and, for Foxglove's Log panel, on ``/events/log``."""
        self._write_json(EVENTS, t_ns, (t_ns / 1e9, event_type, detail), _EVENT_KEYS)
        log = scene.event_log(self.epoch_ns + t_ns, event_type, detail)
        self.write_foxglove(EVENT_LOG, t_ns, log)

    def write_maze(self, maze: Maze, t_ns: int = 0) -> None:
        """The layout on ``/maze`` (once) and its drawing on ``/scene/maze``."""
        layout = {
            "t_s": t_ns / 1e9,
            "name": maze.name,
            "width": maze.width,
            "height": maze.height,
            "cell_m": CELL_M,
            "h_walls": maze.h_walls.tolist(),
            "v_walls": maze.v_walls.tolist(),
            "start": None if maze.start is None else list(maze.start),
            "goals": [list(g) for g in maze.goals],
        }
        self.write(MAZE, t_ns, layout)
        maze_update = scene.maze_scene(maze, self.epoch_ns + t_ns)
        self.write_foxglove(SCENE_MAZE, t_ns, maze_update)

    def write_robot_model(self, body_size_m: tuple[float, float, float], t_ns: int = 0) -> None:
        """The robot body (length, width, height in m) on ``/scene/robot``, drawn at ``/tf``."""
        robot = scene.robot_scene(body_size_m, self.epoch_ns + t_ns)
        self.write_foxglove(SCENE_ROBOT, t_ns, robot)


@contextmanager
def install_signal_close(recorder: Recorder | None) -> Iterator[None]:
    """While active, SIGINT and SIGTERM close the log properly (if there is one), then raise
    RunInterrupted (exit status 130 or 143). The previous handlers come back on exit.

    Signals can only be handled in the main thread; elsewhere this does nothing and the
    caller's ``finally`` (or the recorder's ``with``) closes the log.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    signals = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.getsignal(s) for s in signals}

    def close_on_signal(signum: int, frame: FrameType | None) -> None:
        if recorder is None:
            raise RunInterrupted(signum)
        recorder._on_signal(signum)

    for s in signals:
        signal.signal(s, close_on_signal)
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
