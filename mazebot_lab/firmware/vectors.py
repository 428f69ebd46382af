"""The golden vectors' format (tests/data/golden/control_steps.json), shared by the
generator, the Python and C tests and the AVR run (firmware/simavr/run_vectors.py).

A scenario is ``{"name", "params": ControllerParams fields, "ticks": [...]}``; a tick is
``{"frame": [td x4, flux x3 (whole uT), enc_left, enc_right], "inbox": [host messages],
"out": [13 values], "outbox": [robot messages], "events": [[code, args...]]}``, a message as
``{"kind", fields...}`` (``message_record``).
"""

from __future__ import annotations

import binascii
import struct
from collections.abc import Mapping
from typing import Any

from mazebot_lab.link.messages import (
    FINISH_REASONS,
    HostMessage,
    Message,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    Stopped,
    from_payload,
    to_payload,
)
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.events import MAX_ARGS
from mazebot_lab.robot.frames import ControlFrame, SensorFrame
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.supervisor import TickOutput

NO_DECISION = 255
KINDS: dict[str, type[Message]] = {
    cls.kind: cls for cls in (Plan, NoChange, Resume, PlanRequest, PlanFinished, Stopped)
}


def message_record(message: Message) -> dict[str, Any]:
    return {"kind": message.kind, **to_payload(message)}


def message_of(record: Mapping[str, Any]) -> Message:
    """The message of a ``message_record``."""
    fields = {k: v for k, v in record.items() if k != "kind"}
    return from_payload(KINDS[record["kind"]], fields)


def host_messages(records: list[Mapping[str, Any]]) -> list[HostMessage]:
    """A tick's ``inbox`` as the controller takes it."""
    messages = [message_of(r) for r in records]
    return [m for m in messages if isinstance(m, Plan | NoChange | Resume)]


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list | tuple) else value


def params_from_fields(fields: Mapping[str, Any]) -> ControllerParams:
    """ControllerParams from its fields as JSON gives them (lists for tuples)."""
    return ControllerParams(**{k: _tuples(v) for k, v in fields.items()})


def sensor_frame(values: list[int]) -> SensorFrame:
    """A tick's ``frame`` as the SensorFrame the controllers step on."""
    td, mag, enc = values[:4], values[4:7], values[7:]
    return SensorFrame(0.0, (td[0], td[1], td[2], td[3]), (mag[0], mag[1], mag[2]), enc[0], enc[1])


def frame_values(frame: ControlFrame) -> list[int]:
    return [*frame.td_us, *frame.mag_uT, frame.enc_left, frame.enc_right]


def output_record(out: TickOutput) -> dict[str, Any]:
    """A tick's outputs: ``out``, ``outbox`` and ``events``."""
    c = out.command
    return {
        "out": [
            c.duty_left,
            c.duty_right,
            c.dir_left,
            c.dir_right,
            c.stop_left_at,
            c.stop_right_at,
            c.stop_sum_at,
            Operation(out.operation).code,
            out.action_index,
            -1 if out.action_code is None else out.action_code,
            NO_DECISION if out.decision is None else Decision(out.decision).code,
            out.enc_left_since_reset,
            out.enc_right_since_reset,
        ],
        "outbox": [message_record(m) for m in out.outbox],
        "events": [[int(e.code), *e.args] for e in out.events],
    }


def tick_record(frame: ControlFrame, inbox: list[HostMessage], out: TickOutput) -> dict[str, Any]:
    return {
        "frame": frame_values(frame),
        "inbox": [message_record(m) for m in inbox],
        **output_record(out),
    }


OUTBOX_LETTERS = {"plan_request": b"Q", "plan_finished": b"F", "stopped": b"X"}


def outbox_bytes(message: Message) -> bytes:
    """A sent message as ``mb_message_t``'s kind letter, reason, plan_id and action_index
    (u8, u8, u16, u16, little-endian)."""
    reason = FINISH_REASONS.index(message.reason) if isinstance(message, PlanFinished) else 0
    plan_id = message.plan_id if isinstance(message, PlanRequest | PlanFinished) else 0
    index = message.action_index if isinstance(message, PlanRequest | PlanFinished) else 0
    return OUTBOX_LETTERS[message.kind] + struct.pack("<BHH", reason, plan_id, index)


def tick_crc(tick: Mapping[str, Any]) -> int:
    """CRC-16 (CCITT, init 0xFFFF) of a tick's outputs: the 13 values as little-endian
    int32, each sent message as ``outbox_bytes``, each event's code and MAX_ARGS arguments
    (zero-padded) as int32, as firmware/simavr/vectors_main.c serializes ``mb_output_t``."""
    data = b"".join(struct.pack("<i", v) for v in tick["out"])
    data += b"".join(outbox_bytes(message_of(m)) for m in tick["outbox"])
    for code, *args in tick["events"]:
        data += struct.pack(f"<{1 + MAX_ARGS}i", code, *args, *[0] * (MAX_ARGS - len(args)))
    return binascii.crc_hqx(data, 0xFFFF)
