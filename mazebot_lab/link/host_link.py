"""The host's end of the link, sans-IO: bytes in, bytes out, the time passed in.

``HostLink`` numbers the host's reliable frames, resends one until the robot acknowledges
it (one in flight at a time), acknowledges the robot's reliable frames and drops their
repeats, opens the link with the handshake and notices when the robot falls silent. It
does no I/O and has no clock: the caller feeds what the port read (``feed``), writes what
``poll`` returns, and says what time it is. A simulated link, a serial port and a test
drive it alike (docs/link_protocol.md, "The host's end").
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass

from mazebot_lab.link.codec import Decoder, encode
from mazebot_lab.link.messages import (
    ACK_ACCEPTED,
    ACK_DUPLICATE,
    ACK_REJECTED,
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    HostCommand,
    NoChange,
    Plan,
    PlanChunk,
    PlanFinished,
    PlanRequest,
    Resume,
    Stop,
    Stopped,
    WireMessage,
    plan_chunks,
)

# Robot frames that carry a sequence number and want an acknowledgement.
RELIABLE_FROM_ROBOT = (PlanRequest, PlanFinished, Stopped)


@dataclass(frozen=True)
class HostTiming:
    """The host end's times (backend.link.*)."""

    resend_s: float = 0.4  # no ack within this: send the frame again
    max_resends: int = 20  # then give the message up (0: never)
    heartbeat_s: float = 0.5  # nothing else sent for this long: a heartbeat
    silence_s: float = 3.0  # nothing heard from the robot for this long: silent

    def __post_init__(self) -> None:
        for name in ("resend_s", "heartbeat_s", "silence_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"link {name} {getattr(self, name)} must be > 0")
        if self.max_resends < 0:
            raise ValueError(f"link max_resends {self.max_resends} must be >= 0")


@dataclass
class _InFlight:
    seq: int
    message: Hello | PlanChunk | NoChange | Resume | Stop
    sent_s: float
    resends: int = 0


@dataclass(frozen=True, slots=True)
class Sent:
    """A frame ``poll`` wrote: its sequence number, message, and whether it was a resend."""

    seq: int
    message: WireMessage
    resend: bool
    size: int


class HostLink:
    """The host end of one link session."""

    def __init__(self, timing: HostTiming | None = None, plan_capacity: int | None = None) -> None:
        self.timing = timing or HostTiming()
        self.decoder = Decoder()
        self.plan_capacity = plan_capacity  # the robot's, once the handshake told it
        self.hello: HelloReply | None = None  # the robot's handshake reply
        self.counters: Counter[str] = Counter()
        self.failures: list[str] = []  # messages given up or refused, in words
        self._seq = 0
        self._queue: deque[Hello | PlanChunk | NoChange | Resume | Stop] = deque()
        self._in_flight: _InFlight | None = None
        self._acks: list[Ack] = []
        self._last_robot_seq: int | None = None  # the robot's last reliable frame taken
        self._last_heard_s: float | None = None
        self._last_sent_s: float | None = None
        self._started_s: float | None = None
        self._sent: list[Sent] = []

    # ------------------------------------------------------------------ what the caller sends

    def connect(self, t_s: float) -> None:
        """Open the session: the hello goes first, ahead of anything queued."""
        self._started_s = t_s if self._started_s is None else self._started_s
        self._queue.appendleft(Hello())

    def send(self, command: HostCommand, t_s: float) -> None:
        """Queue a plan (as its chunks), a no-change, a resume or a stop, to be sent reliably.

        ValueError for a plan longer than the robot's buffer (known after the handshake).
        """
        del t_s  # queued now, written by the next poll
        if isinstance(command, Plan):
            capacity = self.plan_capacity
            if capacity is not None and len(command.actions) > capacity:
                raise ValueError(
                    f"plan {command.plan_id} of {len(command.actions)} actions is longer than "
                    f"the robot's plan buffer ({capacity})"
                )
            self._queue.extend(plan_chunks(command))
        elif isinstance(command, Stop):
            # A stop overtakes whatever waits (not what is in flight).
            self._queue.appendleft(command)
        else:
            self._queue.append(command)

    @property
    def pending(self) -> int:
        """Reliable messages not yet acknowledged (in flight or queued)."""
        return len(self._queue) + (self._in_flight is not None)

    @property
    def connected(self) -> bool:
        return self.hello is not None

    # ------------------------------------------------------------------ bytes in

    def feed(self, data: bytes, t_s: float) -> list[WireMessage]:
        """The robot's messages completed by ``data`` (repeats of reliable ones left out);
        acknowledgements are also taken here. Never raises on bad bytes."""
        self.counters["bytes_in"] += len(data)
        out: list[WireMessage] = []
        for frame in self.decoder.feed(data):
            message = frame.message
            self.counters["frames_in"] += 1
            self._last_heard_s = t_s
            if isinstance(message, Ack):
                self._on_ack(message)
            elif isinstance(message, HelloReply):
                self.hello = message
                self.plan_capacity = message.plan_capacity
                if message.last_seq == 0:
                    self._last_robot_seq = None  # the robot numbers afresh from power-on
                if self._hello_in_flight():
                    self._in_flight = None
            elif isinstance(message, RELIABLE_FROM_ROBOT):
                duplicate = frame.seq == self._last_robot_seq
                self._acks.append(Ack(frame.seq, ACK_DUPLICATE if duplicate else ACK_ACCEPTED))
                if duplicate:
                    self.counters["duplicates_in"] += 1
                    continue
                self._last_robot_seq = frame.seq
            elif isinstance(message, Hello | PlanChunk | NoChange | Resume | Stop):
                self.counters["wrong_direction"] += 1
                continue
            out.append(message)
        return out

    def _hello_in_flight(self) -> bool:
        return self._in_flight is not None and isinstance(self._in_flight.message, Hello)

    def _on_ack(self, ack: Ack) -> None:
        flight = self._in_flight
        if flight is None or ack.seq != flight.seq:
            self.counters["stale_acks"] += 1
            return
        self._in_flight = None
        if ack.status == ACK_REJECTED:
            self.counters["rejected"] += 1
            self.failures.append(f"the robot refused {flight.message!r}")
            if isinstance(flight.message, PlanChunk):
                self._drop_plan(flight.message.plan_id)

    def _drop_plan(self, plan_id: int) -> None:
        self._queue = deque(
            m for m in self._queue if not (isinstance(m, PlanChunk) and m.plan_id == plan_id)
        )

    # ------------------------------------------------------------------ bytes out

    def poll(self, t_s: float) -> bytes:
        """The bytes to write now: acknowledgements, a due (re)send, else a heartbeat."""
        if self._started_s is None:
            self._started_s = t_s
        out = bytearray()
        for ack in self._acks:
            out += self._write(0, ack, False)
        self._acks.clear()
        flight = self._in_flight
        if flight is not None and t_s - flight.sent_s >= self.timing.resend_s - 1e-9:
            if self.timing.max_resends and flight.resends >= self.timing.max_resends:
                self.counters["gave_up"] += 1
                self.failures.append(
                    f"no acknowledgement of {flight.message!r} after {flight.resends} resends"
                )
                self._in_flight = None
                if isinstance(flight.message, PlanChunk):
                    self._drop_plan(flight.message.plan_id)
            else:
                flight.resends += 1
                flight.sent_s = t_s
                self.counters["resends"] += 1
                out += self._write(flight.seq, flight.message, True)
        if self._in_flight is None and self._queue:
            message = self._queue.popleft()
            self._seq = self._seq % 255 + 1  # 1..255; 0 marks a frame that wants no ack
            self._in_flight = _InFlight(self._seq, message, t_s)
            out += self._write(self._seq, message, False)
        last = self._last_sent_s
        if not out and (last is None or t_s - last >= self.timing.heartbeat_s - 1e-9):
            out += self._write(0, Heartbeat(), False)
        if out:
            self._last_sent_s = t_s
        self.counters["bytes_out"] += len(out)
        return bytes(out)

    def _write(self, seq: int, message: WireMessage, resend: bool) -> bytes:
        data = encode(seq, message)
        self.counters["frames_out"] += 1
        self._sent.append(Sent(seq, message, resend, len(data)))
        return data

    def drain_sent(self) -> list[Sent]:
        """The frames written since the last call (for the log)."""
        sent, self._sent = self._sent, []
        return sent

    # ------------------------------------------------------------------ silence

    def silence_s(self, t_s: float) -> float:
        """Seconds since the robot was last heard (since the session began, before that)."""
        since = self._last_heard_s if self._last_heard_s is not None else self._started_s
        return 0.0 if since is None else max(0.0, t_s - since)

    def silent(self, t_s: float) -> bool:
        """Nothing heard from the robot for longer than ``timing.silence_s``."""
        return self.silence_s(t_s) > self.timing.silence_s
