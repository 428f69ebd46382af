"""Bytes on the serial link: COBS-framed binary frames with a CRC-16 (docs/link_protocol.md).

A frame on the wire is ``COBS(body) 0x00``; the body is

    LEN  SEQ  TYPE  PAYLOAD[LEN]  CRC16 (little-endian)

with the CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF) of LEN..PAYLOAD. COBS
leaves no zero byte inside a frame, so every 0x00 ends one: a receiver that lost bytes
is back in step at the next 0x00, whatever it received before.

The decoder never raises on bad input: a frame that is oversize, badly stuffed, short, of
the wrong length, with a bad CRC or a payload that makes no message is dropped and counted
by reason; its memory is bounded by MAX_BODY. ``firmware/core/mb_codec.c`` speaks the same
bytes (the golden vectors in tests/data/golden/link_frames.json hold both to them).
"""

from __future__ import annotations

import binascii
import struct
from collections import Counter
from dataclasses import dataclass

from mazebot_lab.frozen import maker
from mazebot_lab.link.messages import (
    ACK_STATUSES,
    CHUNK_ACTIONS,
    FINISH_REASONS,
    MAX_EVENT_ARGS,
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    NoChange,
    PlanChunk,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotEvent,
    Stop,
    Stopped,
    Telemetry,
    WireMessage,
    new_telemetry,
)
from mazebot_lab.robot.plan import PLAN_CAPACITY
from mazebot_lab.sim import _kernels

MAX_PAYLOAD = 40
MAX_BODY = MAX_PAYLOAD + 5  # LEN SEQ TYPE ... CRC CRC
MAX_ENCODED = MAX_BODY + 1  # COBS adds one byte per 254 (a body is shorter)
MAX_WIRE = MAX_ENCODED + 1  # and the 0x00 that ends the frame
MAX_PLAN_ACTIONS = PLAN_CAPACITY  # the robot's plan buffer; longer plans are refused

# Message types (the TYPE byte).
HELLO = 0x01
PLAN_CHUNK = 0x02
NO_CHANGE = 0x03
RESUME = 0x04
STOP = 0x05
ACK = 0x10
HEARTBEAT = 0x11
HELLO_REPLY = 0x81
PLAN_REQUEST = 0x82
PLAN_FINISHED = 0x83
STOPPED = 0x84
TELEMETRY = 0x85
EVENT = 0x86
HOST_TYPES = frozenset({HELLO, PLAN_CHUNK, NO_CHANGE, RESUME, STOP, ACK, HEARTBEAT})
ROBOT_TYPES = frozenset(
    {ACK, HEARTBEAT, HELLO_REPLY, PLAN_REQUEST, PLAN_FINISHED, STOPPED, TELEMETRY, EVENT}
)

# Why a frame was dropped (keys of Decoder.dropped); the first five are the framing's,
# counted alike by the C decoder (enum mb_drop).
OVERSIZE = "oversize"  # more than MAX_ENCODED bytes before a 0x00 (the rest is skipped)
COBS = "cobs"  # a 0x00 inside a COBS block: bytes were lost
SHORT = "short"  # fewer than 5 bytes: no room for LEN, SEQ, TYPE and the CRC
LENGTH = "length"  # LEN does not match the body
CRC = "crc"  # the CRC-16 does not match
MALFORMED = "malformed"  # an unknown type, or a payload of the wrong size or values
FRAMING_DROPS = (OVERSIZE, COBS, SHORT, LENGTH, CRC)

TELEMETRY_FORMAT = "<H4H3hiiBhbBBBBhhB"
TELEMETRY_BYTES = struct.calcsize(TELEMETRY_FORMAT)  # 37


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, no reflection, no final XOR."""
    return binascii.crc_hqx(data, 0xFFFF)


def cobs_encode(data: bytes) -> bytes:
    """``data`` with its zero bytes stuffed away (no 0x00 in the result): each run of
    non-zero bytes after its length code, a run of 254 closed by the code 255. (The
    reference of ``_kernels.cobs_encode``, which ``encode`` frames with.)"""
    out = bytearray()
    for run in bytes(data).split(b"\x00"):
        while len(run) >= 254:
            out.append(255)
            out += run[:254]
            run = run[254:]
        out.append(len(run) + 1)
        out += run
    return bytes(out)


def cobs_decode(encoded: bytes) -> bytes | None:
    """The body of one whole frame's bytes (its 0x00 left off, so none in ``encoded``), or
    None when its blocks do not end with it (bytes were lost). (The reference of
    ``_kernels.cobs_decode``, which the decoder uses.)"""
    out = bytearray()
    i, n = 0, len(encoded)
    while i < n:
        code = encoded[i]
        end = i + code
        if end > n:
            return None
        out += encoded[i + 1 : end]
        i = end
        if i < n and code != 255:
            out.append(0)
    return bytes(out)


_cobs_decode = _kernels.cobs_decode  # cobs_decode in C


@dataclass(frozen=True, slots=True)
class Frame:
    """A whole frame: its sequence number and message."""

    seq: int
    message: WireMessage


@dataclass(frozen=True, slots=True)
class RawFrame:
    """A frame that passed the framing checks: type and payload not yet parsed."""

    seq: int
    type: int
    payload: bytes


def _pack_codes(actions: tuple[int, ...]) -> bytes:
    out = bytearray((len(actions) + 1) // 2)
    for i, code in enumerate(actions):
        out[i // 2] |= code << (4 * (i % 2))
    return bytes(out)


def payload(message: WireMessage) -> tuple[int, bytes]:
    """The type byte and payload of ``message``."""
    match message:
        case Hello():
            return HELLO, bytes([message.protocol])
        case PlanChunk():
            head = struct.pack(
                "<HHHB", message.plan_id, message.total, message.offset, len(message.actions)
            )
            return PLAN_CHUNK, head + _pack_codes(message.actions)
        case NoChange():
            return NO_CHANGE, struct.pack("<H", message.plan_id)
        case Resume():
            return RESUME, b""
        case Stop():
            return STOP, b""
        case Ack():
            return ACK, bytes([message.seq, message.status])
        case Heartbeat():
            return HEARTBEAT, b""
        case HelloReply():
            return HELLO_REPLY, struct.pack(
                "<BBBIHB",
                message.protocol,
                message.firmware_major,
                message.firmware_minor,
                message.tables_hash,
                message.plan_capacity,
                message.last_seq,
            )
        case PlanRequest():
            return PLAN_REQUEST, struct.pack("<HH", message.plan_id, message.action_index)
        case PlanFinished():
            reason = FINISH_REASONS.index(message.reason)
            return PLAN_FINISHED, struct.pack("<HHB", message.plan_id, message.action_index, reason)
        case Stopped():
            return STOPPED, bytes([0])
        case Telemetry():
            m = message
            return TELEMETRY, struct.pack(
                TELEMETRY_FORMAT,
                m.tick,
                *m.td_us,
                *m.mag_uT,
                m.enc_left,
                m.enc_right,
                m.operation,
                m.action_index,
                m.action_code,
                m.decision,
                m.duty_left,
                m.duty_right,
                m.dir_left | (m.dir_right << 1),
                m.enc_left_since_reset,
                m.enc_right_since_reset,
                m.skipped,
            )
        case RobotEvent():
            args = struct.pack(f"<{len(message.args)}i", *message.args)
            return EVENT, bytes([message.code, len(message.args)]) + args
    raise TypeError(f"{message!r} has no frame (a Plan crosses as plan_chunks)")


def encode(seq: int, message: WireMessage) -> bytes:
    """The frame of ``message`` with sequence number ``seq`` (0..255), 0x00-terminated."""
    if not 0 <= seq <= 255:
        raise ValueError(f"sequence number {seq} is not 0..255")
    kind, data = payload(message)
    return _kernels.link_frame(seq, kind, data)  # encode_reference's bytes


def encode_reference(seq: int, message: WireMessage) -> bytes:
    """``encode`` in Python (the reference ``_kernels.link_frame`` is tested against)."""
    kind, data = payload(message)
    body = bytes([len(data), seq, kind]) + data
    body += crc16(body).to_bytes(2, "little")
    return cobs_encode(body) + b"\x00"


def _unpack_codes(data: bytes, count: int) -> tuple[int, ...] | None:
    codes = []
    for i in range(count):
        codes.append((data[i // 2] >> (4 * (i % 2))) & 15)
    if count % 2 and data[-1] >> 4:
        return None  # the unused nibble must be zero: one spelling per chunk
    return tuple(codes)


def parse(kind: int, data: bytes) -> WireMessage | None:
    """The message of a type and payload; None if they make none (the ValueErrors of the
    messages' own checks included)."""
    n = len(data)
    try:
        if kind == HELLO and n == 1:
            return Hello(data[0])
        if kind == PLAN_CHUNK and n >= 8:
            plan_id, total, offset, count = struct.unpack_from("<HHHB", data)
            if not 1 <= count <= CHUNK_ACTIONS or n != 7 + (count + 1) // 2:
                return None
            codes = _unpack_codes(data[7:], count)
            return None if codes is None else PlanChunk(plan_id, total, offset, codes)
        if kind == NO_CHANGE and n == 2:
            return NoChange(struct.unpack("<H", data)[0])
        if kind == RESUME and n == 0:
            return Resume()
        if kind == STOP and n == 0:
            return Stop()
        if kind == ACK and n == 2 and data[1] < len(ACK_STATUSES):
            return Ack(data[0], data[1])
        if kind == HEARTBEAT and n == 0:
            return Heartbeat()
        if kind == HELLO_REPLY and n == 10:
            return HelloReply(*struct.unpack("<BBBIHB", data))
        if kind == PLAN_REQUEST and n == 4:
            return PlanRequest(*struct.unpack("<HH", data))
        if kind == PLAN_FINISHED and n == 5:
            plan_id, index, reason = struct.unpack("<HHB", data)
            if reason >= len(FINISH_REASONS):
                return None
            return PlanFinished(plan_id, index, FINISH_REASONS[reason])
        if kind == STOPPED and n == 1 and data[0] == 0:
            return Stopped("front_stop")
        if kind == TELEMETRY and n == TELEMETRY_BYTES:
            v = struct.unpack(TELEMETRY_FORMAT, data)
            dirs = v[16]
            if dirs > 3:
                return None
            return new_telemetry(
                v[0],  # tick
                (v[1], v[2], v[3], v[4]),  # td_us
                (v[5], v[6], v[7]),  # mag_uT
                v[8],  # enc_left
                v[9],  # enc_right
                v[10],  # operation
                v[11],  # action_index
                v[12],  # action_code
                v[13],  # decision
                v[14],  # duty_left
                v[15],  # duty_right
                dirs & 1,  # dir_left
                dirs >> 1,  # dir_right
                v[17],  # enc_left_since_reset
                v[18],  # enc_right_since_reset
                v[19],  # skipped
            )
        if kind == EVENT and n >= 2 and data[1] <= MAX_EVENT_ARGS and n == 2 + 4 * data[1]:
            args = struct.unpack(f"<{data[1]}i", data[2:])
            return RobotEvent(data[0], tuple(args))
    except ValueError:
        return None
    return None


class FrameDecoder:
    """The framing alone (COBS, LEN, CRC), a byte at a time, as ``mb_decoder_feed`` does."""

    def __init__(self) -> None:
        self._body = bytearray()
        self._encoded = 0  # bytes of the frame so far
        self._remaining = 0  # data bytes left in the current COBS block
        self._code = 0  # the current block's code byte
        self._discarding = False  # an oversize frame: skip to its 0x00
        self.dropped: Counter[str] = Counter()
        self.dropped_bytes = 0  # bytes of dropped frames
        self.frames = 0  # frames that passed the framing checks
        self._raw = bytearray()  # a frame's bytes before its 0x00 arrives, not yet decoded

    @property
    def buffered(self) -> int:
        """Bytes held of the frame under way (at most MAX_BODY)."""
        return len(self._body) + len(self._raw)

    def _reset(self) -> None:
        self._body.clear()
        self._encoded = 0
        self._remaining = 0
        self._code = 0

    def _drop(self, reason: str) -> None:
        self.dropped[reason] += 1
        self.dropped_bytes += self._encoded
        self._reset()

    def feed_raw(self, data: bytes) -> list[RawFrame]:
        """The frames completed by ``data`` that pass the framing checks; never raises.

        A frame is decoded in one go (``cobs_decode``, in C) once its 0x00 has arrived: the
        bytes of a frame still under way are held undecoded until then (at most MAX_BODY of
        them). A frame whose bytes overflow that, or that is badly stuffed, goes a byte at a
        time, as ``mb_decoder_feed`` does; both give the same frames and drop counts.
        """
        if not data:  # nothing arrived (most ticks, one way or the other): nothing changes
            return []
        data = bytes(data)
        if self._raw:  # the start of a frame held from an earlier call
            data = bytes(self._raw) + data
            self._raw.clear()
        pieces = data.split(b"\x00")
        out: list[RawFrame] = []
        last = len(pieces) - 1
        for k, piece in enumerate(pieces):
            clean = not (self._encoded or self._discarding)
            if k == last:  # no 0x00 yet: hold the frame's start, or take it a byte at a time
                if clean and len(piece) <= MAX_BODY:
                    self._raw += piece
                else:
                    out += self._feed_bytes(piece)
                break
            body = _cobs_decode(piece) if clean and 0 < len(piece) <= MAX_ENCODED else None
            if body is None:
                out += self._feed_bytes(piece + b"\x00")
                continue
            n = len(body)
            sound = n >= 5 and body[0] == n - 5
            if sound and crc16(body[:-2]) == int.from_bytes(body[-2:], "little"):
                # _finish's checks pass, and a clean decoder holds nothing to reset
                self.frames += 1
                out.append(_new_raw_frame(body[1], body[2], body[3:-2]))
                continue
            self._body += body
            self._encoded = len(piece)
            self._finish()  # drops it, counting its reason
        return out

    def _feed_bytes(self, data: bytes) -> list[RawFrame]:
        """``feed_raw`` a byte at a time."""
        out: list[RawFrame] = []
        body = self._body
        for byte in data:
            if byte == 0:
                if self._discarding:
                    self._discarding = False
                    self._reset()
                elif self._encoded == 0:
                    pass  # an empty frame: a 0x00 after a 0x00 (a sender may flush with one)
                elif self._remaining:
                    self._drop(COBS)
                else:
                    frame = self._finish()
                    if frame is not None:
                        out.append(frame)
                continue
            if self._discarding:
                self.dropped_bytes += 1
                continue
            self._encoded += 1
            if self._encoded > MAX_ENCODED:
                self._drop(OVERSIZE)
                self._discarding = True
                continue
            if self._remaining == 0:  # a code byte
                if self._encoded > 1 and self._code != 255:
                    body.append(0)
                self._code = byte
                self._remaining = byte - 1
            else:
                body.append(byte)
                self._remaining -= 1
        return out

    def _finish(self) -> RawFrame | None:
        body = bytes(self._body)
        if len(body) < 5:
            self._drop(SHORT)
            return None
        if body[0] != len(body) - 5:
            self._drop(LENGTH)
            return None
        if crc16(body[:-2]) != int.from_bytes(body[-2:], "little"):
            self._drop(CRC)
            return None
        self._reset()
        self.frames += 1
        return RawFrame(body[1], body[2], body[3:-2])


# RawFrame(seq, type, payload) and Frame(seq, message) without their generated __init__
_new_raw_frame = maker(RawFrame)
_new_frame = maker(Frame)


class Decoder(FrameDecoder):
    """Frames in, messages out: feed it whatever arrives."""

    def __init__(self) -> None:
        super().__init__()
        self.last_error: str | None = None

    def feed(self, data: bytes) -> list[Frame]:
        """The frames completed by ``data``, parsed; never raises on bad bytes."""
        if not data:
            return []
        out: list[Frame] = []
        before = sum(self.dropped.values())
        for raw in self.feed_raw(data):
            message = parse(raw.type, raw.payload)
            if message is None:
                self.dropped[MALFORMED] += 1
                self.last_error = (
                    f"{MALFORMED}: type 0x{raw.type:02x} with {len(raw.payload)} payload bytes"
                )
            else:
                out.append(_new_frame(raw.seq, message))
        if sum(self.dropped.values()) > before and self.last_error is None:
            self.last_error = ", ".join(sorted(self.dropped))
        return out
