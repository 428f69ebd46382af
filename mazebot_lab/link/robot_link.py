"""The robot's end of the link: ``firmware/core/mb_link.c`` line for line, in Python.

Pure like the controller: ``receive`` takes the bytes that arrived and the robot's time in
ms, ``take`` hands the control tick the host message that is complete (at most one a
tick), ``hold`` says whether the motors must stand (the host sent a stop, or the watchdog:
no frame from the host for longer than ``watchdog_ms``), and ``transmit`` returns the tick's
bytes: acknowledgements, the handshake reply, the controller's messages (sent reliably,
one in flight), its events, telemetry when it is due and fits the link's budget, else a
heartbeat now and then. docs/link_protocol.md, "The robot's end".
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from mazebot_lab.link.codec import (
    HOST_TYPES,
    MALFORMED,
    TELEMETRY_BYTES,
    FrameDecoder,
    encode,
    parse,
)
from mazebot_lab.link.messages import (
    ACK_ACCEPTED,
    ACK_DUPLICATE,
    ACK_REJECTED,
    HOST_STOP,
    PLAN_CHUNK_REJECTED,
    PROTOCOL_VERSION,
    WATCHDOG_CLEAR,
    WATCHDOG_STOP,
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    HostMessage,
    NoChange,
    Plan,
    PlanChunk,
    Resume,
    RobotEvent,
    RobotMessage,
    Stop,
    Telemetry,
    WireMessage,
    new_telemetry,
)
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.frames import ControlFrame
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.plan import PLAN_CAPACITY
from mazebot_lab.robot.supervisor import TickOutput

FIRMWARE_VERSION = (1, 0)  # MB_FIRMWARE_MAJOR, MB_FIRMWARE_MINOR in firmware/core/mb_link.h
TELEMETRY_WIRE = TELEMETRY_BYTES + 7  # LEN SEQ TYPE CRC CRC, the COBS code byte and the 0x00
MAX_ACKS = 4
MAX_RELIABLE = 4
MAX_LINK_EVENTS = 3
NO_DECISION = 255
# The robot end's counters, in the order of mb_link_t.counts (enum mb_link_count).
COUNTS = (
    "frames_in",
    "wrong_direction",
    MALFORMED,
    "duplicates",
    "busy",
    "rejected",
    "stale_acks",
    "acks_lost",
    "events_lost",
    "outbox_lost",
    "resends",
    "gave_up",
    "telemetry_sent",
    "telemetry_deferred",
    "watchdog_stops",
)


@dataclass(frozen=True)
class RobotLinkParams:
    """The robot end's settings (``mb_link_params_t``); times in ms."""

    tables_hash: int = 0
    watchdog_ms: int = 2000  # 0: no watchdog
    telemetry_every: int = 2  # control ticks per telemetry frame (0: none)
    tx_budget: int = 48  # bytes the link carries in one control tick (9600 baud, 50 ms)
    heartbeat_ms: int = 500
    resend_ms: int = 400
    max_resends: int = 20  # 0: never give up

    def __post_init__(self) -> None:
        for name, top in (
            ("watchdog_ms", 65535),
            ("telemetry_every", 255),
            ("tx_budget", 65535),
            ("heartbeat_ms", 65535),
            ("resend_ms", 65535),
            ("max_resends", 255),
        ):
            value = getattr(self, name)
            if not 0 <= value <= top:
                raise ValueError(f"robot link {name} {value} is not 0..{top}")
        if not 0 <= self.tables_hash <= 0xFFFFFFFF:
            raise ValueError(f"tables hash {self.tables_hash} is not a uint32")


def _elapsed(now_ms: int, then_ms: int) -> int:
    """``now_ms - then_ms`` as the robot's uint32 arithmetic gives it (millis() wraps)."""
    return (now_ms - then_ms) & 0xFFFFFFFF


def _clip(value: int, low: int, high: int) -> int:
    return low if value < low else high if value > high else value


@dataclass
class _Pending:
    """The reliable message in flight."""

    seq: int
    message: RobotMessage
    sent_ms: int
    resends: int = 0


@dataclass
class RobotLink:
    """The robot end of the link for one power-on."""

    params: RobotLinkParams = field(default_factory=RobotLinkParams)

    def __post_init__(self) -> None:
        self.decoder = FrameDecoder()
        self.counters: Counter[str] = Counter()
        self._rx_last_seq = 0  # the host's last reliable frame taken (0: none yet)
        self._heard = False
        self._last_rx_ms = 0
        self._watchdog = False
        self._host_stop = False
        self._hello_pending = True  # a robot announces itself at power-on
        self._acks: list[Ack] = []
        self._link_events: list[RobotEvent] = []
        # the plan being assembled from its chunks, then waiting for the tick
        self._plan_id = 0
        self._plan_total = 0
        self._plan_received = 0
        self._assembling = False
        self._codes = bytearray(PLAN_CAPACITY)
        self._waiting: HostMessage | None = None
        self._tx_seq = 0
        self._queue: list[RobotMessage] = []
        self._in_flight: _Pending | None = None
        self._tick = 0
        self._since_telemetry = 0
        self._last_tx_ms = 0

    @property
    def dropped(self) -> Counter[str]:
        """Frames the decoder dropped, by reason."""
        return self.decoder.dropped

    # ------------------------------------------------------------------ bytes in

    def receive(self, data: bytes, now_ms: int) -> None:
        """Take the bytes that arrived by ``now_ms``; never raises."""
        for raw in self.decoder.feed_raw(data):
            if raw.type not in HOST_TYPES:
                self.counters["wrong_direction"] += 1
                continue
            message = parse(raw.type, raw.payload)
            if message is None:
                self.counters[MALFORMED] += 1
                continue
            self._heard_at(now_ms)
            self._on_frame(raw.seq, message)

    def _heard_at(self, now_ms: int) -> None:
        if self._watchdog:
            self._watchdog = False
            silence = _elapsed(now_ms, self._last_rx_ms)
            self._link_event(WATCHDOG_CLEAR, (_clip(silence, 0, 2**31 - 1),))
        self._heard = True
        self._last_rx_ms = now_ms

    def _link_event(self, code: int, args: tuple[int, ...]) -> None:
        if len(self._link_events) < MAX_LINK_EVENTS:
            self._link_events.append(RobotEvent(code, args))
        else:
            self.counters["events_lost"] += 1

    def _ack(self, seq: int, status: int) -> None:
        if len(self._acks) < MAX_ACKS:
            self._acks.append(Ack(seq, status))
        else:
            self.counters["acks_lost"] += 1

    def _on_frame(self, seq: int, message: WireMessage) -> None:
        self.counters["frames_in"] += 1
        if isinstance(message, Heartbeat):
            return
        if isinstance(message, Ack):
            flight = self._in_flight
            if flight is not None and message.seq == flight.seq:
                self._in_flight = None
            else:
                self.counters["stale_acks"] += 1
            return
        if isinstance(message, Hello):
            self._rx_last_seq = 0
            self._assembling = False
            self._hello_pending = True
            return
        if seq == 0:  # a reliable kind without a sequence number
            self.counters[MALFORMED] += 1
            return
        if seq == self._rx_last_seq:
            self.counters["duplicates"] += 1
            self._ack(seq, ACK_DUPLICATE)
            return
        if self._waiting is not None and not isinstance(message, Stop):
            self.counters["busy"] += 1  # no ack: the host sends it again
            return
        self._rx_last_seq = seq
        if isinstance(message, Stop):
            self._host_stop = True
            self._link_event(HOST_STOP, ())
            self._ack(seq, ACK_ACCEPTED)
        elif isinstance(message, NoChange | Resume):
            if isinstance(message, Resume):
                self._host_stop = False
            self._waiting = message
            self._ack(seq, ACK_ACCEPTED)
        elif isinstance(message, PlanChunk):
            self._ack(seq, ACK_ACCEPTED if self._on_chunk(message) else ACK_REJECTED)

    def _on_chunk(self, chunk: PlanChunk) -> bool:
        if chunk.offset == 0:
            self._assembling = True
            self._plan_id, self._plan_total, self._plan_received = chunk.plan_id, chunk.total, 0
        in_order = (
            self._assembling
            and chunk.plan_id == self._plan_id
            and chunk.total == self._plan_total
            and chunk.offset == self._plan_received
        )
        if not in_order or chunk.total > PLAN_CAPACITY:
            self._assembling = False
            self.counters["rejected"] += 1
            self._link_event(PLAN_CHUNK_REJECTED, (chunk.plan_id, chunk.total, chunk.offset))
            return False
        at = chunk.offset
        self._codes[at : at + len(chunk.actions)] = bytes(chunk.actions)
        self._plan_received += len(chunk.actions)
        if self._plan_received == self._plan_total:
            self._assembling = False
            self._host_stop = False
            self._waiting = Plan(self._plan_id, tuple(self._codes[: self._plan_total]))
        return True

    # ------------------------------------------------------------------ the tick

    def take(self) -> list[HostMessage]:
        """The host message waiting for this tick's controller (none or one)."""
        waiting, self._waiting = self._waiting, None
        return [] if waiting is None else [waiting]

    def hold(self, now_ms: int) -> bool:
        """True when the motors must stand this tick: a host stop, or the watchdog."""
        silence = _elapsed(now_ms, self._last_rx_ms)
        watching = self._heard and self.params.watchdog_ms and not self._watchdog
        if watching and silence > self.params.watchdog_ms:
            self._watchdog = True
            self.counters["watchdog_stops"] += 1
            self._link_event(WATCHDOG_STOP, (_clip(silence, 0, 2**31 - 1),))
        return self._host_stop or self._watchdog

    def transmit(self, out: TickOutput, frame: ControlFrame, now_ms: int, backlog: int) -> bytes:
        """This tick's bytes, given the controller's output, its frame, the time and how
        many bytes still wait in the send buffer."""
        p = self.params
        data = bytearray()
        for message in out.outbox:
            if len(self._queue) < MAX_RELIABLE:
                self._queue.append(message)
            else:
                self.counters["outbox_lost"] += 1
        for ack in self._acks:
            data += encode(0, ack)
        self._acks.clear()
        if self._hello_pending:
            self._hello_pending = False
            major, minor = FIRMWARE_VERSION
            reply = HelloReply(
                PROTOCOL_VERSION, major, minor, p.tables_hash, PLAN_CAPACITY, self._tx_seq
            )
            data += encode(0, reply)
        flight = self._in_flight
        if flight is not None and _elapsed(now_ms, flight.sent_ms) >= p.resend_ms:
            if p.max_resends and flight.resends >= p.max_resends:
                self.counters["gave_up"] += 1
                self._in_flight = None
            else:
                flight.resends += 1
                flight.sent_ms = now_ms
                self.counters["resends"] += 1
                data += encode(flight.seq, flight.message)
        if self._in_flight is None and self._queue:
            message = self._queue.pop(0)
            self._tx_seq = self._tx_seq % 255 + 1
            self._in_flight = _Pending(self._tx_seq, message, now_ms)
            data += encode(self._tx_seq, message)
        for event in out.events:
            args = tuple(_clip(a, -(2**31), 2**31 - 1) for a in event.args)
            data += encode(0, RobotEvent(int(event.code), args))
        for link_event in self._link_events:
            data += encode(0, link_event)
        self._link_events.clear()
        if p.telemetry_every and self._since_telemetry + 1 >= p.telemetry_every:
            if backlog + len(data) + TELEMETRY_WIRE <= p.tx_budget:
                data += encode(0, self._telemetry(out, frame))
                self.counters["telemetry_sent"] += 1
                self._since_telemetry = 0
            else:
                self.counters["telemetry_deferred"] += 1
                self._since_telemetry = min(self._since_telemetry + 1, 255)
        else:
            self._since_telemetry = min(self._since_telemetry + 1, 255)
        if not data and p.heartbeat_ms and _elapsed(now_ms, self._last_tx_ms) >= p.heartbeat_ms:
            data += encode(0, Heartbeat())
        if data:
            self._last_tx_ms = now_ms
        self._tick = (self._tick + 1) & 0xFFFF
        return bytes(data)

    def _telemetry(self, out: TickOutput, frame: ControlFrame) -> Telemetry:
        held = self._host_stop or self._watchdog
        c = out.command
        return new_telemetry(
            self._tick,
            (
                _clip(frame.td_us[0], 0, 65535),
                _clip(frame.td_us[1], 0, 65535),
                _clip(frame.td_us[2], 0, 65535),
                _clip(frame.td_us[3], 0, 65535),
            ),
            (
                _clip(frame.mag_uT[0], -32768, 32767),
                _clip(frame.mag_uT[1], -32768, 32767),
                _clip(frame.mag_uT[2], -32768, 32767),
            ),
            _clip(frame.enc_left, -(2**31), 2**31 - 1),  # enc_left
            _clip(frame.enc_right, -(2**31), 2**31 - 1),  # enc_right
            Operation(out.operation).code,
            _clip(out.action_index, -32768, 32767),
            -1 if out.action_code is None else out.action_code,
            NO_DECISION if out.decision is None else Decision(out.decision).code,
            0 if held else c.duty_left,
            0 if held else c.duty_right,
            c.dir_left,
            c.dir_right,
            _clip(out.enc_left_since_reset, -32768, 32767),
            _clip(out.enc_right_since_reset, -32768, 32767),
            min(self._since_telemetry, 255),  # skipped
        )
