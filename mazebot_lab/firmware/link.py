"""The control core's link (``firmware/core/mb_codec.c``, ``mb_link.c``) behind the Python
interfaces (``link.codec.FrameDecoder``, ``link.robot_link.RobotLink``), so the two can be held
to the same bytes (golden vectors, fuzzing) and the simulator can run the C robot end with
``controller.implementation=firmware``."""

from __future__ import annotations

import ctypes
from collections import Counter

from mazebot_lab.firmware.controller import core_library, from_message
from mazebot_lab.firmware.structs import (
    MAX_EVENTS,
    MAX_OUTBOX,
    MbDecoder,
    MbFrame,
    MbHostFrame,
    MbLink,
    MbLinkParams,
    MbMessage,
    MbOutput,
)
from mazebot_lab.link import codec
from mazebot_lab.link.codec import FRAMING_DROPS, MAX_WIRE, RawFrame
from mazebot_lab.link.messages import (
    FINISH_REASONS,
    Ack,
    Heartbeat,
    Hello,
    HostMessage,
    NoChange,
    Plan,
    PlanChunk,
    PlanFinished,
    PlanRequest,
    Resume,
    Stop,
    WireMessage,
)
from mazebot_lab.link.robot_link import COUNTS, RobotLinkParams
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.frames import ControlFrame
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.supervisor import TickOutput

NO_DECISION = 255
KIND_LETTERS = {"plan_request": "Q", "plan_finished": "F", "stopped": "X"}


class CoreFrameDecoder:
    """``FrameDecoder.feed_raw`` on the C decoder."""

    def __init__(self) -> None:
        self._lib = core_library()
        self._decoder = MbDecoder()
        self._lib.decoder_init(ctypes.byref(self._decoder))

    def feed_raw(self, data: bytes) -> list[RawFrame]:
        out: list[RawFrame] = []
        feed, decoder = self._lib.decoder_feed, self._decoder
        for byte in data:
            if feed(ctypes.byref(decoder), byte):
                body = bytes(decoder.body[: decoder.body[0] + 3])
                out.append(RawFrame(body[1], body[2], body[3:]))
        return out

    @property
    def dropped(self) -> Counter[str]:
        counts = self._decoder.dropped
        return Counter({r: counts[i] for i, r in enumerate(FRAMING_DROPS) if counts[i]})

    @property
    def buffered(self) -> int:
        return int(self._decoder.length)


def core_parse_host(raw: RawFrame) -> WireMessage | bool | None:
    """The C parser's reading of a frame, from the fields it filled in: False for a
    robot-to-host type, None for a payload that makes no host message."""
    lib = core_library()
    if not lib.is_host_type(raw.type):
        return False
    body = (ctypes.c_uint8 * (len(raw.payload) + 5))(
        len(raw.payload), raw.seq, raw.type, *raw.payload, 0, 0
    )
    f = MbHostFrame()
    if not lib.parse_host(body, ctypes.byref(f)):
        return None
    match raw.type:
        case codec.HELLO:
            return Hello(f.value)
        case codec.PLAN_CHUNK:
            codes = tuple((f.codes[i // 2] >> (4 * (i % 2))) & 15 for i in range(f.value))
            return PlanChunk(f.plan_id, f.total, f.offset, codes)
        case codec.NO_CHANGE:
            return NoChange(f.plan_id)
        case codec.RESUME:
            return Resume()
        case codec.STOP:
            return Stop()
        case codec.ACK:
            return Ack(f.value, f.status)
    return Heartbeat()


def core_encode(seq: int, kind: int, payload: bytes) -> bytes:
    """The C encoder's frame for (seq, type, payload); ValueError when it refuses it."""
    out = (ctypes.c_uint8 * MAX_WIRE)()
    data = (ctypes.c_uint8 * max(len(payload), 1))(*payload)
    n = core_library().encode_frame(seq, kind, data, len(payload), out, MAX_WIRE)
    if n == 0:
        raise ValueError(f"the core's encoder refuses type 0x{kind:02x} of {len(payload)} bytes")
    return bytes(out[:n])


def link_params_struct(params: RobotLinkParams) -> MbLinkParams:
    c = MbLinkParams()
    for name in (
        "tables_hash",
        "watchdog_ms",
        "tx_budget",
        "heartbeat_ms",
        "resend_ms",
        "telemetry_every",
        "max_resends",
    ):
        setattr(c, name, getattr(params, name))
    return c


def to_output(out: TickOutput) -> MbOutput:
    """A TickOutput as the C struct (what mb_link_tx reads of it)."""
    c = MbOutput()
    m = out.command
    c.command.duty_left, c.command.duty_right = m.duty_left, m.duty_right
    c.command.dir_left, c.command.dir_right = m.dir_left, m.dir_right
    c.command.stop_left_at, c.command.stop_right_at = m.stop_left_at, m.stop_right_at
    c.command.stop_sum_at = m.stop_sum_at
    c.operation = Operation(out.operation).code
    c.decision = NO_DECISION if out.decision is None else Decision(out.decision).code
    c.action_code = -1 if out.action_code is None else out.action_code
    c.action_index = out.action_index
    c.enc_left_since_reset = out.enc_left_since_reset
    c.enc_right_since_reset = out.enc_right_since_reset
    c.n_events = min(len(out.events), MAX_EVENTS)
    for i, event in enumerate(out.events[:MAX_EVENTS]):
        c.events[i].code = int(event.code)
        c.events[i].args[: len(event.args)] = event.args
    c.n_outbox = min(len(out.outbox), MAX_OUTBOX)
    for i, message in enumerate(out.outbox[:MAX_OUTBOX]):
        o = c.outbox[i]
        o.kind = ord(KIND_LETTERS[message.kind])
        if isinstance(message, PlanRequest | PlanFinished):
            o.plan_id, o.action_index = message.plan_id, message.action_index
        if isinstance(message, PlanFinished):
            o.reason = FINISH_REASONS.index(message.reason)
    return c


def _frame(frame: ControlFrame) -> MbFrame:
    c = MbFrame()
    c.td_us[:] = [max(0, min(v, 65535)) for v in frame.td_us]
    c.mag_uT[:] = [max(-32768, min(v, 32767)) for v in frame.mag_uT]
    c.enc_left, c.enc_right = frame.enc_left, frame.enc_right
    return c


TX_CAPACITY = 1024  # more than a tick can send (acks, reply, events, telemetry)


class CoreRobotLink:
    """``RobotLink`` on the C robot end (``mb_link_t``)."""

    def __init__(self, params: RobotLinkParams) -> None:
        self.params = params
        self._lib = core_library()
        self._params = link_params_struct(params)
        self._link = MbLink()
        self._tx = (ctypes.c_uint8 * TX_CAPACITY)()
        self._lib.link_init(ctypes.byref(self._link), ctypes.byref(self._params))

    def receive(self, data: bytes, now_ms: int) -> None:
        if data:
            buffer = (ctypes.c_uint8 * len(data)).from_buffer_copy(data)
            self._lib.link_rx_bytes(ctypes.byref(self._link), buffer, len(data), now_ms)

    def take(self) -> list[HostMessage]:
        taken = MbMessage()
        if not self._lib.link_take(ctypes.byref(self._link), ctypes.byref(taken)):
            return []
        message = from_message(taken)
        if not isinstance(message, Plan | NoChange | Resume):
            raise ValueError(f"the core's link handed the controller {message!r}")
        return [message]

    def hold(self, now_ms: int) -> bool:
        return bool(self._lib.link_hold(ctypes.byref(self._link), now_ms))

    def transmit(self, out: TickOutput, frame: ControlFrame, now_ms: int, backlog: int) -> bytes:
        c_out, c_frame = to_output(out), _frame(frame)
        n = self._lib.link_tx_buffer(
            ctypes.byref(self._link),
            ctypes.byref(c_out),
            ctypes.byref(c_frame),
            now_ms,
            min(backlog, 65535),
            self._tx,
            TX_CAPACITY,
        )
        if n > TX_CAPACITY:
            raise RuntimeError(f"the core's link sent {n} bytes in one tick")
        return bytes(self._tx[:n])

    @property
    def counters(self) -> Counter[str]:
        counts = self._link.counts
        return Counter({name: counts[i] for i, name in enumerate(COUNTS) if counts[i]})

    @property
    def dropped(self) -> Counter[str]:
        counts = self._link.decoder.dropped
        return Counter({r: counts[i] for i, r in enumerate(FRAMING_DROPS) if counts[i]})
