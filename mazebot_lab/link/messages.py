"""The messages that cross the Bluetooth link between the host and the robot.

Host -> robot: a plan (one action code per cell, Table 1), "no change", or resume after a
front stop. Robot -> host: a plan request (more than half the body is in a new cell), the
end of a plan, a front stop. Each kind has a ``kind`` string for logs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, TypeVar

from mazebot_lab.frozen import field_names, maker
from mazebot_lab.robot.actions import ACTION_CODES
from mazebot_lab.sim import _kernels

PLAN_ID_MAX = 65535  # a uint16 on the firmware
ACTION_INDEX_MAX = 65535

FinishReason = Literal["stop", "actions_ran_out"]
StopReason = Literal["front_stop"]
FINISH_REASONS: tuple[FinishReason, ...] = ("stop", "actions_ran_out")
STOP_REASONS: tuple[StopReason, ...] = ("front_stop",)


def _check_uint16(name: str, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= PLAN_ID_MAX:
        raise ValueError(f"{name} {value!r} must be an integer 0..{PLAN_ID_MAX}")


@dataclass(frozen=True, slots=True)
class Plan:
    """A new action sequence (one code per cell, at least one); its first action is for
    the next 'change orientation'."""

    kind: ClassVar[str] = "plan"
    plan_id: int
    actions: tuple[int, ...]

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        if not self.actions:
            raise ValueError("a plan needs at least one action (its last cell's stop)")
        bad = [a for a in self.actions if isinstance(a, bool) or a not in ACTION_CODES]
        if bad:
            raise ValueError(f"plan actions {bad} are not action codes 0..4")


@dataclass(frozen=True, slots=True)
class NoChange:
    """The host's answer to a plan request: keep executing plan ``plan_id``."""

    kind: ClassVar[str] = "no_change"
    plan_id: int

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)


@dataclass(frozen=True, slots=True)
class Resume:
    """A human cleared the obstacle after a front stop: carry on."""

    kind: ClassVar[str] = "resume"


@dataclass(frozen=True, slots=True)
class PlanRequest:
    """More than half the body is in the cell of ``action_index`` of plan ``plan_id``."""

    kind: ClassVar[str] = "plan_request"
    plan_id: int
    action_index: int

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        _check_uint16("action_index", self.action_index)


@dataclass(frozen=True, slots=True)
class PlanFinished:
    """The loop ended at ``action_index``: on action 4, or after the last action."""

    kind: ClassVar[str] = "plan_finished"
    plan_id: int
    action_index: int
    reason: FinishReason

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        _check_uint16("action_index", self.action_index)
        if self.reason not in FINISH_REASONS:
            raise ValueError(f"finish reason {self.reason!r} is not one of {FINISH_REASONS}")


@dataclass(frozen=True, slots=True)
class Stopped:
    """The robot stopped completely and waits for a human (a front reading below 60 us)."""

    kind: ClassVar[str] = "stopped"
    reason: StopReason

    def __post_init__(self) -> None:
        if self.reason not in STOP_REASONS:
            raise ValueError(f"stop reason {self.reason!r} is not one of {STOP_REASONS}")


HostMessage = Plan | NoChange | Resume
RobotMessage = PlanRequest | PlanFinished | Stopped
Message = HostMessage | RobotMessage


M = TypeVar("M", bound=Message)


def to_payload(message: Message | WireMessage) -> dict[str, Any]:
    """The message's fields as JSON values (tuples as lists): the log's /link payload.

    Every field is a number, a string or a flat tuple of numbers, so this is
    ``dataclasses.asdict`` without its deep copy (a tenth of its cost)."""
    payload: dict[str, Any] = {}
    cls: type = type(message)
    for name in field_names(cls):
        value = getattr(message, name)
        payload[name] = list(value) if isinstance(value, tuple) else value
    return payload


def from_payload(cls: type[M], fields: Mapping[str, Any]) -> M:
    """The inverse of ``to_payload``; TypeError or ValueError for fields that do not fit."""
    values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
    return cls(**values)


# --------------------------------------------------------------------------- link layer
# Messages of the link itself (docs/link_protocol.md): they never reach the controller.

PROTOCOL_VERSION = 1
ACK_ACCEPTED, ACK_DUPLICATE, ACK_REJECTED = range(3)
ACK_STATUSES = ("accepted", "duplicate", "rejected")


def _check_uint(name: str, value: int, bits: int) -> None:
    top = (1 << bits) - 1
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= top:
        raise ValueError(f"{name} {value!r} must be an integer 0..{top}")


def _check_int(name: str, value: int, bits: int) -> None:
    low, high = -(1 << (bits - 1)), (1 << (bits - 1)) - 1
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"{name} {value!r} must be an integer {low}..{high}")


@dataclass(frozen=True, slots=True)
class Hello:
    """Host -> robot: the handshake's opening, with the host's protocol version."""

    kind: ClassVar[str] = "hello"
    protocol: int = PROTOCOL_VERSION

    def __post_init__(self) -> None:
        _check_uint("protocol", self.protocol, 8)


@dataclass(frozen=True, slots=True)
class HelloReply:
    """Robot -> host: its protocol version, firmware version, the hash of its generated
    tables (``mazebot_lab.link.tables_hash``), its plan buffer's capacity, and the sequence
    number of its last reliable frame (0: none since power-on)."""

    kind: ClassVar[str] = "hello_reply"
    protocol: int
    firmware_major: int
    firmware_minor: int
    tables_hash: int
    plan_capacity: int
    last_seq: int = 0

    def __post_init__(self) -> None:
        _check_uint("last_seq", self.last_seq, 8)
        _check_uint("protocol", self.protocol, 8)
        _check_uint("firmware_major", self.firmware_major, 8)
        _check_uint("firmware_minor", self.firmware_minor, 8)
        _check_uint("tables_hash", self.tables_hash, 32)
        _check_uint("plan_capacity", self.plan_capacity, 16)


@dataclass(frozen=True, slots=True)
class Ack:
    """Either way: the frame with sequence number ``seq`` arrived (``status`` one of
    ACK_STATUSES' indices)."""

    kind: ClassVar[str] = "ack"
    seq: int
    status: int = ACK_ACCEPTED

    def __post_init__(self) -> None:
        _check_uint("seq", self.seq, 8)
        if self.status not in range(len(ACK_STATUSES)):
            raise ValueError(f"ack status {self.status!r} is not 0..{len(ACK_STATUSES) - 1}")


@dataclass(frozen=True, slots=True)
class Heartbeat:
    """Either way: "still here" when nothing else was sent for a while."""

    kind: ClassVar[str] = "heartbeat"


@dataclass(frozen=True, slots=True)
class Stop:
    """Host -> robot: stop the motors now and wait for a resume or a new plan."""

    kind: ClassVar[str] = "stop"


@dataclass(frozen=True, slots=True)
class PlanChunk:
    """Host -> robot: codes ``offset`` .. ``offset + len(actions) - 1`` of plan ``plan_id``
    of ``total`` actions (a plan crosses the link in chunks of at most CHUNK_ACTIONS)."""

    kind: ClassVar[str] = "plan_chunk"
    plan_id: int
    total: int
    offset: int
    actions: tuple[int, ...]

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        _check_uint16("total", self.total)
        _check_uint16("offset", self.offset)
        if not 1 <= len(self.actions) <= CHUNK_ACTIONS:
            raise ValueError(f"a plan chunk carries 1..{CHUNK_ACTIONS} actions")
        if self.offset + len(self.actions) > self.total:
            raise ValueError(
                f"chunk {self.offset}+{len(self.actions)} runs past the plan's {self.total}"
            )
        bad = [a for a in self.actions if isinstance(a, bool) or a not in ACTION_CODES]
        if bad:
            raise ValueError(f"plan actions {bad} are not action codes 0..4")


CHUNK_ACTIONS = 32  # action codes per chunk, two to a byte


def plan_chunks(plan: Plan) -> list[PlanChunk]:
    """``plan`` as the chunks that carry it, in order."""
    n = len(plan.actions)
    return [
        PlanChunk(plan.plan_id, n, at, plan.actions[at : at + CHUNK_ACTIONS])
        for at in range(0, n, CHUNK_ACTIONS)
    ]


TD_FIELDS = ("front_left_us", "front_right_us", "side_left_us", "side_right_us")


@dataclass(frozen=True, slots=True)
class Telemetry:
    """Robot -> host: one control tick's sensor frame and state. ``tick`` counts control
    ticks since power-on (mod 65536); ``skipped`` is how many ticks since the previous
    telemetry were not sent (thinning by rate or by bandwidth), saturating at 255."""

    kind: ClassVar[str] = "telemetry"
    tick: int
    td_us: tuple[int, int, int, int]
    mag_uT: tuple[int, int, int]
    enc_left: int
    enc_right: int
    operation: int
    action_index: int
    action_code: int  # -1: none
    decision: int  # 255: none
    duty_left: int
    duty_right: int
    dir_left: int
    dir_right: int
    enc_left_since_reset: int
    enc_right_since_reset: int
    skipped: int

    def __post_init__(self) -> None:
        td, mag = self.td_us, self.mag_uT
        if len(td) == 4 and len(mag) == 3:
            values = (
                self.tick, *td, *mag, self.enc_left, self.enc_right, self.operation,
                self.action_index, self.action_code, self.decision, self.duty_left,
                self.duty_right, self.dir_left, self.dir_right, self.enc_left_since_reset,
                self.enc_right_since_reset, self.skipped,
            )  # fmt: skip
            if _kernels.ints_within(values, _TELEMETRY_LOW, _TELEMETRY_HIGH):
                return  # every field a plain int in its range: _check would pass
        self._check()

    def _check(self) -> None:
        """Each field's type and range, naming the first bad one."""
        _check_uint("tick", self.tick, 16)
        if len(self.td_us) != 4 or len(self.mag_uT) != 3:
            raise ValueError("telemetry needs 4 td values and 3 flux values")
        for v in self.td_us:
            _check_uint("td_us", v, 16)
        for v in self.mag_uT:
            _check_int("mag_uT", v, 16)
        _check_int("enc_left", self.enc_left, 32)
        _check_int("enc_right", self.enc_right, 32)
        _check_uint("operation", self.operation, 8)
        _check_int("action_index", self.action_index, 16)
        _check_int("action_code", self.action_code, 8)
        _check_uint("decision", self.decision, 8)
        _check_uint("duty_left", self.duty_left, 8)
        _check_uint("duty_right", self.duty_right, 8)
        _check_uint("dir_left", self.dir_left, 1)
        _check_uint("dir_right", self.dir_right, 1)
        _check_int("enc_left_since_reset", self.enc_left_since_reset, 16)
        _check_int("enc_right_since_reset", self.enc_right_since_reset, 16)
        _check_uint("skipped", self.skipped, 8)


# Telemetry(*fields), every field in order, checked as its __init__ checks them, without
# the generated __init__'s Python call a field (each telemetry is made twice: by the robot
# and by the host that reads it)
new_telemetry = maker(Telemetry)

# Telemetry's fields' ranges, in __post_init__'s order (its checks, at once, in C)
_TELEMETRY_BITS = (
    (False, 16), *[(False, 16)] * 4, *[(True, 16)] * 3, (True, 32), (True, 32), (False, 8),
    (True, 16), (True, 8), (False, 8), (False, 8), (False, 8), (False, 1), (False, 1),
    (True, 16), (True, 16), (False, 8),
)  # fmt: skip
_TELEMETRY_LOW = tuple(-(1 << (b - 1)) if signed else 0 for signed, b in _TELEMETRY_BITS)
_TELEMETRY_HIGH = tuple(
    (1 << (b - 1)) - 1 if signed else (1 << b) - 1 for signed, b in _TELEMETRY_BITS
)

MAX_EVENT_ARGS = 5


@dataclass(frozen=True, slots=True)
class RobotEvent:
    """Robot -> host: an event as its code and integer arguments (the controller's
    ``EventCode`` values, and the link's own from LINK_EVENT_BASE on)."""

    kind: ClassVar[str] = "event"
    code: int
    args: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        _check_uint("code", self.code, 8)
        if len(self.args) > MAX_EVENT_ARGS:
            raise ValueError(f"an event carries at most {MAX_EVENT_ARGS} arguments")
        for v in self.args:
            _check_int("event argument", v, 32)


# The link's own event codes (the controller's EventCode values stay below).
LINK_EVENT_BASE = 100
WATCHDOG_STOP = 100  # no frame from the host for args[0] ms: motors stopped
WATCHDOG_CLEAR = 101  # the host is heard again after args[0] ms of silence
HOST_STOP = 102  # the host sent a stop
PLAN_CHUNK_REJECTED = 103  # plan_id, total, offset: out of order or too long
LINK_EVENTS = {
    WATCHDOG_STOP: "watchdog_stop",
    WATCHDOG_CLEAR: "watchdog_clear",
    HOST_STOP: "host_stop",
    PLAN_CHUNK_REJECTED: "plan_chunk_rejected",
}

# Host commands that HostLink sends reliably; the controller sees only HostMessage.
HostCommand = Plan | NoChange | Resume | Stop
# Everything that has a frame on the wire (a Plan crosses as PlanChunks).
WireMessage = (
    Hello
    | HelloReply
    | Ack
    | Heartbeat
    | Stop
    | PlanChunk
    | NoChange
    | Resume
    | PlanRequest
    | PlanFinished
    | Stopped
    | Telemetry
    | RobotEvent
)
# Kinds that are the link's own: a /link record of one of these is no controller input.
LINK_KINDS = frozenset(
    c.kind for c in (Hello, HelloReply, Ack, Heartbeat, Stop, PlanChunk, Telemetry, RobotEvent)
)
