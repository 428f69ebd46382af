"""The MCAP log's layout, in one place: topic names, their schemas and message fields.

Each topic's JSON Schema lives in ``schemas/`` next to this module and is written into
every log that uses the topic, so a log describes itself. The field names are read from
those files; units are in the names (DESIGN section 3).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"

# The metadata record every mazebot_lab log carries, and its keys (all values are strings).
METADATA_NAME = "mazebot_lab"
META_CONFIG = "config"  # the whole composed config, YAML
META_SEED = "seed"
META_VERSION = "version"  # mazebot_lab's package version
META_GIT_COMMIT = "git_commit"  # present when known

REFLECTANCE = "/sensors/reflectance"
MAGNETOMETER = "/sensors/magnetometer"
ENCODERS = "/sensors/encoders"
CONTROL_STATE = "/control/state"
TRUTH_POSE = "/truth/pose"
CAMERA_POSE = "/camera/pose"
LINK = "/link"
EVENTS = "/events"
MAZE = "/maze"
TF = "/tf"
SCENE_MAZE = "/scene/maze"
SCENE_ROBOT = "/scene/robot"
SCENE_TRAIL = "/scene/trail"  # the robot's true path, one line strip per second of it

# Foxglove's frame names: poses are in the maze frame, the robot model is drawn in its own.
MAZE_FRAME = "maze"
ROBOT_FRAME = "robot"


@dataclass(frozen=True)
class Topic:
    """A topic and the JSON Schema its messages follow."""

    name: str
    schema_name: str  # Foxglove recognises its well-known schemas by this name
    schema_file: str
    schema: dict[str, Any] = field(repr=False, compare=False)
    schema_bytes: bytes = field(repr=False, compare=False)

    @property
    def fields(self) -> tuple[str, ...]:
        """The top-level message fields, in schema order."""
        return tuple(self.schema["properties"])

    @property
    def required(self) -> tuple[str, ...]:
        return tuple(self.schema.get("required", ()))


def _topic(name: str, schema_file: str) -> Topic:
    data = resources.files("mazebot_lab.logs").joinpath("schemas", schema_file).read_bytes()
    schema = json.loads(data)
    return Topic(name, schema["title"], schema_file, schema, data)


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
        _topic(TF, "foxglove_frame_transform.json"),
        _topic(SCENE_MAZE, "foxglove_scene_update.json"),
        _topic(SCENE_ROBOT, "foxglove_scene_update.json"),
        _topic(SCENE_TRAIL, "foxglove_scene_update.json"),
    )
}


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
