"""The link's binary framing: golden frames, round trips, and garbage that never crashes."""

from __future__ import annotations

import dataclasses
import json

import pytest
from fuzz import fuzz, mutated
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.link.codec import (
    COBS,
    CRC,
    LENGTH,
    MALFORMED,
    MAX_BODY,
    MAX_WIRE,
    OVERSIZE,
    SHORT,
    Decoder,
    Frame,
    cobs_decode,
    cobs_encode,
    crc16,
    encode,
    encode_reference,
)
from mazebot_lab.link.messages import (
    CHUNK_ACTIONS,
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    NoChange,
    Plan,
    PlanChunk,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotEvent,
    Stop,
    Stopped,
    Telemetry,
    WireMessage,
    from_payload,
    plan_chunks,
    to_payload,
)
from mazebot_lab.sim import _kernels

TELEMETRY = Telemetry(
    tick=513,
    td_us=(2000, 48, 61, 0),
    mag_uT=(-12, -301, 400),
    enc_left=123456,
    enc_right=-5,
    operation=2,
    action_index=-1,
    action_code=-1,
    decision=255,
    duty_left=120,
    duty_right=50,
    dir_left=1,
    dir_right=0,
    enc_left_since_reset=-32768,
    enc_right_since_reset=32767,
    skipped=1,
)

# The frames the firmware must produce and parse byte for byte (docs/link_protocol.md).
GOLDEN: list[tuple[int, WireMessage, str]] = [
    (1, Hello(), "070101010154e600"),
    (2, PlanChunk(7, 7, 0, (0, 1, 2, 0, 3, 0, 4)), "050b020207020701010807100203045cdc00"),
    (3, NoChange(7), "050203030703940e00"),
    (4, Resume(), "01050404dc4000"),
    (5, Stop(), "01050505cc6300"),
    (0, Ack(3, 0), "020203100303bf4300"),
    (0, Heartbeat(), "010104118cce00"),
    (0, HelloReply(1, 1, 0, 0xDEADBEEF, 286, 7), "020a048101010aefbeadde1e0107e38f00"),
    (9, PlanRequest(7, 3), "0504098207020303c71a00"),
    (10, PlanFinished(7, 6, "stop"), "05050a8307020601037a4500"),
    (11, Stopped("front_stop"), "04010b8403d9d500"),
    (
        0,
        RobotEvent(0, (1, -300, 20, 30, 31)),
        "02160286030501010106d4feffff140101021e0101021f010103c0ce00",
    ),
]


def test_the_golden_frames_match_what_the_encoder_writes_and_decode_back() -> None:
    for seq, message, wire in GOLDEN:
        assert encode(seq, message).hex() == wire, message
        assert Decoder().feed(bytes.fromhex(wire)) == [Frame(seq, message)]


def test_a_frame_holds_no_zero_but_its_last_byte() -> None:
    for seq, message, _ in GOLDEN:
        data = encode(seq, message)
        assert data[-1] == 0 and 0 not in data[:-1]


def test_cobs_and_crc_by_their_textbook_examples() -> None:
    assert cobs_encode(b"\x00") == b"\x01\x01"
    assert cobs_encode(b"\x11\x22\x00\x33") == b"\x03\x11\x22\x02\x33"
    assert cobs_encode(bytes(range(1, 255))) == b"\xff" + bytes(range(1, 255)) + b"\x01"
    assert crc16(b"123456789") == 0x29B1  # CRC-16/CCITT-FALSE's check value


uint16 = st.integers(0, 65535)
int32 = st.integers(-(2**31), 2**31 - 1)


@st.composite
def chunks(draw: st.DrawFn) -> PlanChunk:
    codes = draw(st.lists(st.integers(0, 4), min_size=1, max_size=CHUNK_ACTIONS).map(tuple))
    offset = draw(st.integers(0, 300))
    return PlanChunk(draw(uint16), offset + len(codes) + draw(st.integers(0, 9)), offset, codes)


telemetry = st.builds(
    Telemetry,
    tick=uint16,
    td_us=st.tuples(uint16, uint16, uint16, uint16),
    mag_uT=st.tuples(*[st.integers(-32768, 32767)] * 3),
    enc_left=int32,
    enc_right=int32,
    operation=st.integers(0, 4),
    action_index=st.integers(-32768, 32767),
    action_code=st.integers(-1, 4),
    decision=st.sampled_from([0, 1, 2, 255]),
    duty_left=st.integers(0, 255),
    duty_right=st.integers(0, 255),
    dir_left=st.integers(0, 1),
    dir_right=st.integers(0, 1),
    enc_left_since_reset=st.integers(-32768, 32767),
    enc_right_since_reset=st.integers(-32768, 32767),
    skipped=st.integers(0, 255),
)
messages: st.SearchStrategy[WireMessage] = st.one_of(
    st.builds(Hello, st.integers(0, 255)),
    chunks(),
    st.builds(NoChange, uint16),
    st.just(Resume()),
    st.just(Stop()),
    st.builds(Ack, st.integers(0, 255), st.integers(0, 2)),
    st.just(Heartbeat()),
    st.builds(
        HelloReply,
        st.integers(0, 255),
        st.integers(0, 255),
        st.integers(0, 255),
        st.integers(0, 2**32 - 1),
        uint16,
        st.integers(0, 255),
    ),
    st.builds(PlanRequest, uint16, uint16),
    st.builds(PlanFinished, uint16, uint16, st.sampled_from(["stop", "actions_ran_out"])),
    st.just(Stopped("front_stop")),
    telemetry,
    st.builds(RobotEvent, st.integers(0, 255), st.lists(int32, max_size=5).map(tuple)),
)
frames = st.lists(st.tuples(st.integers(0, 255), messages), max_size=8)


@fuzz(300)
@given(frames)
def test_round_trip_of_random_messages(sent: list[tuple[int, WireMessage]]) -> None:
    data = b"".join(encode(seq, m) for seq, m in sent)
    assert all(len(encode(seq, m)) <= MAX_WIRE for seq, m in sent)
    decoder = Decoder()
    assert decoder.feed(data) == [Frame(seq, m) for seq, m in sent]
    assert sum(decoder.dropped.values()) == 0


@fuzz(100)
@given(frames, st.integers(1, 7))
def test_byte_by_byte_feeding_gives_the_same_frames(
    sent: list[tuple[int, WireMessage]], chunk: int
) -> None:
    data = b"".join(encode(seq, m) for seq, m in sent)
    decoder = Decoder()
    got = [f for i in range(0, len(data), chunk) for f in decoder.feed(data[i : i + chunk])]
    assert got == [Frame(seq, m) for seq, m in sent]


@fuzz(300)
@given(st.binary(max_size=600))
def test_random_bytes_never_crash_and_stay_bounded(data: bytes) -> None:
    decoder = Decoder()
    for i in range(0, len(data), 13):
        decoder.feed(data[i : i + 13])
        assert decoder.buffered <= MAX_BODY


@fuzz(300)
@given(st.data())
def test_a_mutated_stream_keeps_the_frames_it_did_not_touch(data: st.DataObject) -> None:
    sent = data.draw(frames)
    wires = [encode(seq, m) for seq, m in sent]
    broken = data.draw(mutated(b"".join(wires)))
    decoder = Decoder()
    received = decoder.feed(broken + b"\x00" + wires[-1] if wires else broken)
    # Every frame that came out whole was sent (the CRC lets through only 1 in 65536 of
    # corrupted frames; these cases are fixed and found none), and the stream resynchronises.
    for frame in received[:-1] if wires else received:
        assert frame in [Frame(seq, m) for seq, m in sent]
    if wires:
        assert received[-1] == Frame(*sent[-1])


@pytest.mark.parametrize(
    "wire,reason",
    [
        (encode(3, NoChange(7))[:-3] + b"\x00", COBS),  # bytes lost inside a block
        (b"\x03\x01\x02\x00", SHORT),
        (cobs_encode(b"\x05\x01\x03\x07\x00") + b"\x00", LENGTH),
        (bytes([encode(3, NoChange(7))[0] ^ 0]) + encode(3, NoChange(7))[1:-2] + b"\x55\x00", CRC),
        (b"\x01" * 60 + b"\x00", OVERSIZE),
    ],
)
def test_a_bad_frame_is_dropped_with_its_reason_and_the_next_one_read(
    wire: bytes, reason: str
) -> None:
    decoder = Decoder()
    assert decoder.feed(wire + encode(1, Resume())) == [Frame(1, Resume())]
    assert decoder.dropped == {reason: 1}


def _frame(seq: int, kind: int, payload: bytes) -> bytes:
    body = bytes([len(payload), seq, kind]) + payload
    return cobs_encode(body + crc16(body).to_bytes(2, "little")) + b"\x00"


@pytest.mark.parametrize(
    "wire",
    [
        _frame(1, 0x7F, b""),  # unknown type
        _frame(1, 0x03, b"\x07"),  # no_change one byte short
        _frame(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 2, 0x50])),  # action code 5
        _frame(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 1, 0x10])),  # an odd count's spare nibble
        _frame(1, 0x02, bytes([7, 0, 1, 0, 0, 0, 2, 0x10])),  # runs past its total
        _frame(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 0])),  # no codes
        _frame(0, 0x83, bytes([7, 0, 6, 0, 2])),  # finish reason 2
        _frame(0, 0x84, b"\x01"),  # stop reason 1
        _frame(0, 0x86, bytes([1, 6]) + bytes(24)),  # six event arguments
        _frame(0, 0x10, bytes([1, 3])),  # ack status 3
    ],
)
def test_a_payload_that_makes_no_message_is_malformed(wire: bytes) -> None:
    decoder = Decoder()
    assert decoder.feed(wire) == []
    assert decoder.dropped == {MALFORMED: 1}


def test_an_oversize_run_is_skipped_to_its_zero_and_counted_once() -> None:
    decoder = Decoder()
    assert decoder.feed(b"\x07" * 500 + b"\x00" + encode(2, Stop())) == [Frame(2, Stop())]
    assert decoder.dropped == {OVERSIZE: 1}
    assert decoder.dropped_bytes == 500


def test_empty_frames_are_ignored() -> None:
    decoder = Decoder()
    assert decoder.feed(b"\x00\x00" + encode(2, Stop()) + b"\x00") == [Frame(2, Stop())]
    assert not decoder.dropped


def test_a_plan_crosses_in_chunks_of_32_codes() -> None:
    plan = Plan(9, tuple(i % 5 for i in range(70)))
    parts = plan_chunks(plan)
    assert [(c.offset, len(c.actions)) for c in parts] == [(0, 32), (32, 32), (64, 6)]
    assert tuple(a for c in parts for a in c.actions) == plan.actions
    assert max(len(encode(255, c)) for c in parts) == 30


def test_telemetry_is_44_bytes_on_the_wire_and_round_trips() -> None:
    wire = encode(0, TELEMETRY)
    assert len(wire) == 44
    assert Decoder().feed(wire) == [Frame(0, TELEMETRY)]


def test_plans_have_no_frame_of_their_own() -> None:
    with pytest.raises(TypeError, match="plan_chunks"):
        encode(1, Plan(1, (4,)))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "build,match",
    [
        (lambda: Plan(1, ()), "at least one action"),
        (lambda: Plan(1, (0, 5)), r"actions \[5\]"),
        (lambda: Plan(70000, (4,)), "plan_id 70000"),
        (lambda: PlanFinished(1, 0, "done"), "finish reason 'done'"),  # type: ignore[arg-type]
        (lambda: Stopped("tired"), "stop reason 'tired'"),  # type: ignore[arg-type]
        (lambda: PlanChunk(1, 3, 2, (0, 0)), "runs past"),
        (lambda: Ack(256), "seq 256"),
        (lambda: RobotEvent(1, (0,) * 6), "at most 5"),
        (lambda: encode(256, Stop()), "sequence number 256"),
    ],
)
def test_messages_refuse_values_the_link_cannot_carry(build: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        build()  # type: ignore[operator]


@given(st.lists(st.integers(0, 4), min_size=1, max_size=20), st.integers(0, 65535))
def test_a_message_round_trips_through_its_log_payload(actions: list[int], plan_id: int) -> None:
    plan = Plan(plan_id, tuple(actions))
    assert from_payload(Plan, json.loads(json.dumps(to_payload(plan)))) == plan


def _cobs_encode_bytewise(data: bytes) -> bytes:
    """COBS a byte at a time, as the firmware's encoder writes it."""
    out, block = bytearray(), bytearray()
    for byte in data:
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
        else:
            block.append(byte)
            if len(block) == 254:
                out.append(255)
                out += block
                block.clear()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


@given(st.binary(max_size=700))
def test_cobs_encode_is_the_bytewise_encoder(data: bytes) -> None:
    assert cobs_encode(data) == _cobs_encode_bytewise(data)
    assert 0 not in cobs_encode(data)


def _stream(draw: st.DrawFn) -> bytes:
    """Frames of the robot's messages, some damaged, with stray bytes between them."""
    out = bytearray()
    for seq in range(draw(st.integers(0, 8))):
        message = Heartbeat() if seq % 3 == 2 else Ack(seq % 256, seq % 2)
        wire = bytearray(encode(seq % 256, message))
        damage = draw(st.sampled_from(["none", "flip", "cut", "zero", "junk", "long"]))
        if damage == "flip" and len(wire) > 2:
            wire[draw(st.integers(0, len(wire) - 2))] ^= draw(st.integers(1, 255))
        elif damage == "cut":
            wire = wire[: draw(st.integers(0, len(wire) - 1))]
        elif damage == "zero" and len(wire) > 2:
            wire[draw(st.integers(0, len(wire) - 2))] = 0
        elif damage == "junk":
            wire[:0] = draw(st.binary(max_size=6))
        elif damage == "long":
            stray = draw(st.binary(min_size=MAX_WIRE, max_size=MAX_WIRE + 30))
            wire[:0] = stray.replace(b"\0", b"\1")  # an oversize frame before this one
        out += wire
    return bytes(out)


@st.composite
def _stream_and_cuts(draw: st.DrawFn) -> tuple[bytes, list[int]]:
    stream = _stream(draw)
    cuts = sorted(draw(st.lists(st.integers(0, len(stream)), max_size=6)))
    return stream, cuts


@given(_stream_and_cuts())
def test_whole_frames_at_once_are_the_bytewise_decoder(case: tuple[bytes, list[int]]) -> None:
    """Fed in any pieces, the decoder's one-go path gives the frames, drop counts and
    dropped bytes of feeding it a byte at a time."""
    stream, cuts = case
    fast, slow = Decoder(), Decoder()
    got, want = [], []
    for a, b in zip([0, *cuts], [*cuts, len(stream)], strict=True):
        got += fast.feed_raw(stream[a:b])
        want += slow._feed_bytes(stream[a:b])
    assert got == want
    assert (fast.dropped, fast.dropped_bytes, fast.frames) == (
        slow.dropped,
        slow.dropped_bytes,
        slow.frames,
    )
    # a frame still under way: the one-go path holds its bytes undecoded, within bounds
    assert fast.buffered <= MAX_BODY
    # and ends it as the bytewise decoder does
    assert fast.feed_raw(b"\x00") == slow._feed_bytes(b"\x00")
    assert (fast.dropped, fast.dropped_bytes, fast.frames, fast.buffered) == (
        slow.dropped,
        slow.dropped_bytes,
        slow.frames,
        slow.buffered,
    )


@given(st.binary(max_size=700))
def test_cobs_decode_undoes_the_encoder(data: bytes) -> None:
    encoded = cobs_encode(data)
    assert cobs_decode(encoded) == data
    if encoded[0] > 1:  # a first block cut short: bytes were lost
        assert cobs_decode(encoded[: encoded[0] - 1]) is None


# bytes with long runs of non-zero bytes (COBS's 254-byte blocks) and runs of zeros
_STUFFABLE = st.binary(max_size=700) | st.lists(
    st.binary(min_size=1, max_size=600).map(lambda b: b.replace(b"\x00", b"\x07"))
    | st.just(b"\x00" * 3)
    | st.just(b"\x01" * 254),
    max_size=5,
).map(b"".join)


@given(_STUFFABLE)
def test_the_compiled_cobs_is_the_python_cobs(data: bytes) -> None:
    """``_kernels.cobs_encode`` and ``cobs_decode`` give the Python functions' bytes, on any
    data and on any zero-free bytes (damaged frames included)."""
    encoded = _kernels.cobs_encode(data)
    assert encoded == cobs_encode(data)
    assert _kernels.cobs_decode(encoded) == data
    stray = data.replace(b"\x00", b"")  # zero-free bytes: not always a whole frame
    assert _kernels.cobs_decode(stray) == cobs_decode(stray)
    for cut in (1, 2, 255):
        assert _kernels.cobs_decode(encoded[:-cut]) == cobs_decode(encoded[:-cut])


def test_the_compiled_cobs_decode_refuses_a_zero_code() -> None:
    """A 0x00 ends a frame, so none is inside one: the compiled decoder answers None where
    the Python one, which is never handed one, would loop."""
    assert _kernels.cobs_decode(b"\x03\x11\x22\x00\x01") is None
    assert _kernels.cobs_decode(b"") == b""


@fuzz(300)
@given(st.integers(0, 255), messages)
def test_a_frame_is_the_python_encoders_frame(seq: int, message: WireMessage) -> None:
    """``encode`` (``_kernels.link_frame``: LEN, SEQ, TYPE, payload and CRC-16 under COBS)
    writes ``encode_reference``'s bytes for every message."""
    assert encode(seq, message) == encode_reference(seq, message)


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=255))
def test_any_payload_is_framed_as_the_python_encoder_frames_it(
    seq: int, kind: int, data: bytes
) -> None:
    body = bytes([len(data), seq, kind]) + data
    body += crc16(body).to_bytes(2, "little")
    assert _kernels.link_frame(seq, kind, data) == cobs_encode(body) + b"\x00"


def test_a_frame_the_protocol_cannot_hold_is_refused() -> None:
    with pytest.raises(ValueError, match="payload of 256 bytes is over 255"):
        _kernels.link_frame(0, 1, bytes(256))
    with pytest.raises(ValueError, match=r"seq 256 and kind 1 must be 0\.\.255"):
        _kernels.link_frame(256, 1, b"")
    with pytest.raises(TypeError):
        _kernels.link_frame(0, 1, "text")  # type: ignore[arg-type]


_FIELD = (
    st.integers(-(2**33), 2**33)
    | st.sampled_from([0, 1, 255, 256, -1, 65535, 65536])
    | st.booleans()
)


@given(st.lists(st.tuples(st.integers(0, 20), _FIELD), max_size=3))
def test_telemetrys_compiled_check_passes_only_what_its_own_checks_pass(
    changes: list[tuple[int, int]],
) -> None:
    """Telemetry's range checks at once in C (``_kernels.ints_within``) accept exactly the
    fields its checks one by one accept; what they refuse, it refuses naming the field.
    (Fields all 0, in range, with up to three of them set to any value.)"""
    fields = [0] * 21
    for i, value in changes:
        fields[i] = value
    tick, *rest = fields
    td, mag, tail = tuple(rest[:4]), tuple(rest[4:7]), rest[7:]
    try:
        Telemetry(tick, td, mag, *tail)  # type: ignore[arg-type]
    except ValueError as e:
        accepted, error = False, str(e)
    else:
        accepted, error = True, ""
    probe = object.__new__(Telemetry)
    for name, value in zip(
        [f.name for f in dataclasses.fields(Telemetry)], [tick, td, mag, *tail], strict=True
    ):
        object.__setattr__(probe, name, value)
    try:
        probe._check()
    except ValueError as e:
        assert not accepted and error == str(e)
    else:
        assert accepted
