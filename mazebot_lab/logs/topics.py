"""The MCAP log's layout, in one place: topic names, their schemas and message fields.

mazebot_lab's own topics are JSON with a JSON Schema from ``schemas/`` next to this module;
Foxglove's topics (the 3D scene, the transform, the event log, the camera's pose, its
frames and lens) are
protobuf with Foxglove's official schemas, as foxglove-sdk ships and encodes them. Every
log carries the schemas of its topics, so it describes itself. Units are in the JSON field
names (DESIGN section 3).

Foxglove reads a JSON schema for its fields' types and hides a topic whose schema it cannot
read: it takes one type a field (no union types, no ``null``, no arrays of arrays), so every
field of the topics its layout shows names a single type, and a field that may be null
(``/control/state``'s ``decision``) names its other values' type and lists null in its enum.
``/maze`` (2-D wall arrays) and ``/link`` (a payload that is an object or raw text) are
beyond what it reads: Foxglove draws the maze from ``/scene/maze``, and pandas reads both.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

from foxglove import messages as foxglove_messages

SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"
PROTOBUF = "protobuf"  # Foxglove's topics: schema and message encoding

# The metadata record every mazebot_lab log carries, and its keys (all values are strings).
METADATA_NAME = "mazebot_lab"
META_CONFIG = "config"  # the whole composed config, YAML
META_SEED = "seed"
META_VERSION = "version"  # mazebot_lab's package version
META_GIT_COMMIT = "git_commit"  # present when known
# Log time = this epoch (ns since 1970, from the config) + sim time, so that Foxglove shows a
# date, not 1970; the loader subtracts it again. Absent in older logs (epoch 0).
META_LOG_EPOCH_NS = "log_epoch_ns"

REFLECTANCE = "/sensors/reflectance"
MAGNETOMETER = "/sensors/magnetometer"
ENCODERS = "/sensors/encoders"
CONTROL_STATE = "/control/state"
TRUTH_POSE = "/truth/pose"
CAMERA_POSE = "/camera/pose"
CAMERA_POSE_IN_FRAME = "/camera/pose_in_frame"  # the same pose as foxglove.PoseInFrame
# The overhead camera's frames (JPEG) and its lens, when sensors.camera.image_log_hz > 0.
CAMERA_IMAGE = "/camera/image"
CAMERA_CALIBRATION = "/camera/calibration"
LINK = "/link"
EVENTS = "/events"
EVENT_LOG = "/events/log"  # the same events as foxglove.Log, for Foxglove's Log panel
MAZE = "/maze"
TF = "/tf"
SCENE_MAZE = "/scene/maze"
SCENE_ROBOT = "/scene/robot"
SCENE_TRAIL = "/scene/trail"  # the robot's true path so far, once a second of sim time

# Foxglove's frame names: poses are in the maze frame, the robot model is drawn in its own.
MAZE_FRAME = "maze"
ROBOT_FRAME = "robot"
CAMERA_FRAME = "camera"  # the overhead camera's optical frame (its images and calibration)


@dataclass(frozen=True)
class Topic:
    """A topic, its schema and how its messages are encoded."""

    name: str
    schema_name: str  # Foxglove recognises its well-known schemas by this name
    schema_encoding: str
    message_encoding: str
    schema_bytes: bytes = field(repr=False, compare=False)
    schema: dict[str, Any] | None = field(default=None, repr=False, compare=False)  # JSON only

    @property
    def fields(self) -> tuple[str, ...]:
        """The top-level message fields of a JSON topic, in schema order."""
        return tuple(self._json_schema()["properties"])

    @property
    def required(self) -> tuple[str, ...]:
        return tuple(self._json_schema().get("required", ()))

    def _json_schema(self) -> dict[str, Any]:
        if self.schema is None:
            raise ValueError(f"{self.name!r} is a {self.schema_encoding} topic, not a JSON one")
        return self.schema


def _topic(name: str, schema_file: str) -> Topic:
    data = resources.files("mazebot_lab.logs").joinpath("schemas", schema_file).read_bytes()
    schema = json.loads(data)
    return Topic(name, schema["title"], SCHEMA_ENCODING, MESSAGE_ENCODING, data, schema)


def _foxglove_topic(name: str, message_type: Any) -> Topic:
    schema = message_type.get_schema()
    return Topic(name, schema.name, schema.encoding, PROTOBUF, bytes(schema.data))


TOPICS: dict[str, Topic] = {
    t.name: t
    for t in (
        _topic(REFLECTANCE, "reflectance.json"),
        _topic(MAGNETOMETER, "magnetometer.json"),
        _topic(ENCODERS, "encoders.json"),
        _topic(CONTROL_STATE, "control_state.json"),
        _topic(TRUTH_POSE, "pose.json"),
        _topic(CAMERA_POSE, "pose.json"),
        _topic(LINK, "link.json"),
        _topic(EVENTS, "event.json"),
        _topic(MAZE, "maze.json"),
        _foxglove_topic(CAMERA_POSE_IN_FRAME, foxglove_messages.PoseInFrame),
        _foxglove_topic(CAMERA_IMAGE, foxglove_messages.CompressedImage),
        _foxglove_topic(CAMERA_CALIBRATION, foxglove_messages.CameraCalibration),
        _foxglove_topic(EVENT_LOG, foxglove_messages.Log),
        _foxglove_topic(TF, foxglove_messages.FrameTransform),
        _foxglove_topic(SCENE_MAZE, foxglove_messages.SceneUpdate),
        _foxglove_topic(SCENE_ROBOT, foxglove_messages.SceneUpdate),
        _foxglove_topic(SCENE_TRAIL, foxglove_messages.SceneUpdate),
    )
}


# The JSON topics Foxglove cannot read (see above), for tests/test_logs_recorder.py.
FOXGLOVE_UNREADABLE = frozenset({MAZE, LINK})


def object_fields(schema: dict[str, Any]) -> tuple[str, ...]:
    """Top-level fields that may hold an object (``/link``'s ``payload``)."""
    out = []
    for name, prop in schema.get("properties", {}).items():
        kind = prop.get("type") if isinstance(prop, dict) else None
        if kind == "object" or (isinstance(kind, list) and "object" in kind):
            out.append(name)
    return tuple(out)


def xy_fields(schema: dict[str, Any]) -> tuple[str, ...]:
    """Top-level fields that hold an [x, y] pair (e.g. ``cell``): two-item integer arrays."""
    return tuple(
        name
        for name, prop in schema.get("properties", {}).items()
        if isinstance(prop, dict)
        and prop.get("type") == "array"
        and prop.get("minItems") == 2
        and prop.get("maxItems") == 2
    )
