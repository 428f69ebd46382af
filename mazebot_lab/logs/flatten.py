"""Foxglove's protobuf messages as flat table rows: one scalar per column, units in names.

A transform or a pose becomes ``x_m``, ``y_m``, ``z_m`` and its yaw ``theta_rad`` (the log's
rotations are all about +z); a log message its level name, name and message; a scene update
one row per primitive (cube or line) with its entity, place, size, colour and, for a line,
its number of points (the path itself is ``/truth/pose``); a compressed image its frame,
format and size in bytes (the pixels, decoded, only when asked: ``images=True``). Other
protobuf messages are flattened generically: nested fields joined with ``_``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from google.protobuf.json_format import MessageToDict
from google.protobuf.message import DecodeError, Message
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

from mazebot_lab.logs.errors import LogError

Row = dict[str, Any]


def yaw_rad(q: Any) -> float:
    """The rotation about +z of a quaternion (x, y, z, w)."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def _place(position: Any, orientation: Any) -> Row:
    return {
        "x_m": position.x,
        "y_m": position.y,
        "z_m": position.z,
        "theta_rad": yaw_rad(orientation),
    }


def _frame_transform(m: Any) -> list[Row]:
    return [
        {
            "parent_frame_id": m.parent_frame_id,
            "child_frame_id": m.child_frame_id,
            **_place(m.translation, m.rotation),
        }
    ]


def _pose_in_frame(m: Any) -> list[Row]:
    return [{"frame_id": m.frame_id, **_place(m.pose.position, m.pose.orientation)}]


def _log(m: Any) -> list[Row]:
    level = m.DESCRIPTOR.fields_by_name["level"].enum_type.values_by_number[m.level].name
    return [{"level": level, "name": m.name, "message": m.message}]


def _color(c: Any) -> Row:
    return {"color_r": c.r, "color_g": c.g, "color_b": c.b, "color_a": c.a}


def _scene_update(m: Any) -> list[Row]:
    rows: list[Row] = []
    for e in m.entities:
        head = {"entity_id": e.id, "frame_id": e.frame_id}
        for c in e.cubes:
            rows.append(
                {
                    **head,
                    "primitive": "cube",
                    **_place(c.pose.position, c.pose.orientation),
                    "size_x_m": c.size.x,
                    "size_y_m": c.size.y,
                    "size_z_m": c.size.z,
                    **_color(c.color),
                }
            )
        for line in e.lines:
            rows.append(
                {
                    **head,
                    "primitive": "line",
                    **_place(line.pose.position, line.pose.orientation),
                    "thickness_m": line.thickness,
                    "points": len(line.points),
                    **_color(line.color),
                }
            )
    return rows


def _compressed_image(m: Any) -> list[Row]:
    return [{"frame_id": m.frame_id, "format": m.format, "bytes": len(m.data)}]


def _decoded_image(m: Any) -> list[Row]:
    """The image's metadata and its pixels (a numpy array; grey frames stay 2-D)."""
    import cv2  # only a loader asked for pixels needs OpenCV

    row = _compressed_image(m)[0]
    pixels = cv2.imdecode(np.frombuffer(m.data, np.uint8), cv2.IMREAD_UNCHANGED)
    if pixels is None:
        raise DecodeError(f"its {m.format} data ({len(m.data)} bytes) is not an image")
    row["image"] = pixels
    return [row]


def _generic(m: Message) -> list[Row]:
    def flat(prefix: str, value: Any, out: Row) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                flat(f"{prefix}_{k}" if prefix else k, v, out)
        else:
            out[prefix] = value

    row: Row = {}
    flat("", MessageToDict(m, preserving_proto_field_name=True), row)
    row.pop("timestamp_sec", None)
    row.pop("timestamp_nsec", None)
    return [row]


FLATTENERS: dict[str, Callable[[Any], list[Row]]] = {
    "foxglove.FrameTransform": _frame_transform,
    "foxglove.PoseInFrame": _pose_in_frame,
    "foxglove.Log": _log,
    "foxglove.SceneUpdate": _scene_update,
    "foxglove.CompressedImage": _compressed_image,
}


def protobuf_rows(
    path: Path | str,
    topic: str,
    schema: Schema | None,
    times_s: npt.NDArray[np.float64],
    payloads: Sequence[bytes],
    images: bool = False,
) -> tuple[list[float], list[Row]]:
    """The rows of a protobuf topic's messages, each with its time (a message may give
    several rows, or none); ``images``: compressed images with their pixels."""
    where = f"messages on {topic!r} in {str(path)!r}"
    if schema is None:
        raise LogError(f"{where} have no schema to decode them with")
    try:
        decode = DecoderFactory().decoder_for("protobuf", schema)
    except Exception as e:  # a damaged descriptor: protobuf raises several types
        raise LogError(f"{where}: their schema {schema.name!r} does not load: {e}") from None
    if decode is None:
        raise LogError(f"{where}: schema {schema.name!r} is not a protobuf schema")
    flatten = FLATTENERS.get(schema.name, _generic)
    if images and schema.name == "foxglove.CompressedImage":
        flatten = _decoded_image
    times: list[float] = []
    rows: list[Row] = []
    for t_s, data in zip(times_s, payloads, strict=True):
        try:
            message_rows = flatten(decode(data))
        except DecodeError as e:
            raise LogError(f"{where}: a message at {t_s:.3f} s does not decode: {e}") from None
        rows.extend(message_rows)
        times.extend([float(t_s)] * len(message_rows))
    return times, rows
