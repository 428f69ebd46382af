"""Bytes on the serial link: one ASCII line per message, NMEA-like, for a tiny parser.

Frame: ``$<K>[,<field>...]*<HH>\\n`` where ``K`` is one letter for the kind, fields are
decimal integers or a one-letter code, and ``HH`` is the XOR of every byte between ``$``
and ``*``, two uppercase hex digits. A ``\\r`` before the ``\\n`` is accepted.

  host -> robot   ``$P,<plan_id>,<codes>``  codes one digit per action, e.g. ``$P,7,0120304``
                  ``$N,<plan_id>``          no change
                  ``$R``                    resume after a front stop
  robot -> host   ``$Q,<plan_id>,<action_index>``            plan request
                  ``$F,<plan_id>,<action_index>,<S|E>``      finished: stop | actions ran out
                  ``$X,<F>``                                 stopped: front stop

The decoder never raises on bad input: a malformed, oversize, truncated or bad-checksum
frame is dropped and counted by reason, and decoding resynchronises on the next ``$``.
"""

from __future__ import annotations

from collections import Counter

from mazebot_lab.link.messages import (
    FinishReason,
    Message,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    Stopped,
    StopReason,
)

MAX_FRAME_BYTES = 300  # '$' to '\n' inclusive: the firmware's line buffer
MAX_PLAN_ACTIONS = MAX_FRAME_BYTES - len("$P,65535,*HH\r\n")

_FINISH_CODES: dict[FinishReason, str] = {"stop": "S", "actions_ran_out": "E"}
_FINISH_REASONS: dict[str, FinishReason] = {v: k for k, v in _FINISH_CODES.items()}
_STOP_CODES: dict[StopReason, str] = {"front_stop": "F"}
_STOP_REASONS: dict[str, StopReason] = {v: k for k, v in _STOP_CODES.items()}

# Why a frame was dropped (keys of Decoder.dropped).
OVERSIZE = "oversize"  # longer than MAX_FRAME_BYTES before its '\n'
TRUNCATED = "truncated"  # a new '$' before the '\n'
NO_CHECKSUM = "no_checksum"  # no '*HH' before the '\n'
BAD_CHECKSUM = "bad_checksum"
MALFORMED = "malformed"  # unknown kind, wrong fields, out-of-range values


def checksum(body: bytes) -> int:
    """XOR of the bytes between '$' and '*'."""
    value = 0
    for byte in body:
        value ^= byte
    return value


def _body(message: Message) -> str:
    if isinstance(message, Plan):
        if len(message.actions) > MAX_PLAN_ACTIONS:
            raise ValueError(
                f"plan of {len(message.actions)} actions is longer than the link's "
                f"{MAX_PLAN_ACTIONS}"
            )
        return f"P,{message.plan_id},{''.join(str(a) for a in message.actions)}"
    if isinstance(message, NoChange):
        return f"N,{message.plan_id}"
    if isinstance(message, Resume):
        return "R"
    if isinstance(message, PlanRequest):
        return f"Q,{message.plan_id},{message.action_index}"
    if isinstance(message, PlanFinished):
        return f"F,{message.plan_id},{message.action_index},{_FINISH_CODES[message.reason]}"
    return f"X,{_STOP_CODES[message.reason]}"


def encode(message: Message) -> bytes:
    """One frame, '\\n'-terminated."""
    body = _body(message).encode("ascii")
    return b"$" + body + b"*" + f"{checksum(body):02X}".encode("ascii") + b"\n"


def _uint16(field: bytes) -> int:
    # Canonical decimal only (no sign, no leading zeros), so a frame has one spelling.
    if not field.isdigit() or len(field) > 5 or (len(field) > 1 and field[0:1] == b"0"):
        raise ValueError(f"bad number {field!r}")
    value = int(field)
    if value > 65535:
        raise ValueError(f"number {value} out of range")
    return value


def _parse_body(body: bytes) -> Message:
    """A message from the bytes between '$' and '*'; ValueError if they do not make one."""
    kind, *fields = body.split(b",")
    if kind == b"P" and len(fields) == 2:
        codes = fields[1]
        if not codes.isdigit():
            raise ValueError(f"bad action codes {codes!r}")
        return Plan(_uint16(fields[0]), tuple(c - ord("0") for c in codes))
    if kind == b"N" and len(fields) == 1:
        return NoChange(_uint16(fields[0]))
    if kind == b"R" and not fields:
        return Resume()
    if kind == b"Q" and len(fields) == 2:
        return PlanRequest(_uint16(fields[0]), _uint16(fields[1]))
    if kind == b"F" and len(fields) == 3 and fields[2].decode("ascii") in _FINISH_REASONS:
        reason = _FINISH_REASONS[fields[2].decode("ascii")]
        return PlanFinished(_uint16(fields[0]), _uint16(fields[1]), reason)
    if kind == b"X" and len(fields) == 1 and fields[0].decode("ascii") in _STOP_REASONS:
        return Stopped(_STOP_REASONS[fields[0].decode("ascii")])
    raise ValueError(f"unknown frame {body!r}")


_HEX = b"0123456789ABCDEF"


class Decoder:
    """A streaming decoder: feed it whatever arrives, get the whole messages back."""

    def __init__(self) -> None:
        self._frame = bytearray()  # from '$' on, while inside a frame
        self._in_frame = False
        self.dropped: Counter[str] = Counter()  # dropped frames by reason
        self.skipped_bytes = 0  # bytes outside any frame
        self.last_error: str | None = None  # why the last frame was dropped

    def feed(self, data: bytes) -> list[Message]:
        """The messages completed by ``data``; never raises on bad bytes."""
        messages: list[Message] = []
        for byte in data:
            if byte == 0x24:  # '$' always starts a frame, whatever came before
                if self._in_frame:
                    self._drop(TRUNCATED, "a new '$' before the end of the frame")
                self._frame.clear()
                self._frame.append(byte)
                self._in_frame = True
            elif not self._in_frame:
                self.skipped_bytes += 1
            elif byte == 0x0A:  # '\n'
                message = self._finish()
                if message is not None:
                    messages.append(message)
            elif len(self._frame) + 1 >= MAX_FRAME_BYTES:  # no room left for the '\n'
                self._drop(OVERSIZE, f"no end of frame within {MAX_FRAME_BYTES} bytes")
            else:
                self._frame.append(byte)
        return messages

    def _drop(self, reason: str, detail: str) -> None:
        self.dropped[reason] += 1
        self.last_error = f"{reason}: {detail}"
        self._frame.clear()
        self._in_frame = False

    def _finish(self) -> Message | None:
        frame = bytes(self._frame)
        if frame.endswith(b"\r"):
            frame = frame[:-1]
        if len(frame) < 4 or frame[-3] != 0x2A:  # '*'
            self._drop(NO_CHECKSUM, f"no '*HH' in {frame[:40]!r}")
            return None
        body, sent = frame[1:-3], frame[-2:]
        if sent[0] not in _HEX or sent[1] not in _HEX:
            self._drop(BAD_CHECKSUM, f"checksum {sent!r} is not two uppercase hex digits")
            return None
        if int(sent, 16) != checksum(body):
            self._drop(BAD_CHECKSUM, f"checksum {sent.decode()} != {checksum(body):02X}")
            return None
        try:
            message = _parse_body(body)
        except (ValueError, UnicodeDecodeError) as error:
            self._drop(MALFORMED, str(error))
            return None
        self._frame.clear()
        self._in_frame = False
        return message
