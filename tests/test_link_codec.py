"""The serial link's line framing: golden frames, round trips, and garbage that never crashes."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.link.codec import (
    BAD_CHECKSUM,
    MALFORMED,
    MAX_FRAME_BYTES,
    MAX_PLAN_ACTIONS,
    NO_CHECKSUM,
    OVERSIZE,
    TRUNCATED,
    Decoder,
    encode,
)
from mazebot_lab.link.messages import (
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

# The frames the firmware must produce and parse byte for byte.
GOLDEN: list[tuple[Message, bytes]] = [
    (Plan(7, (0, 1, 2, 0, 3, 0, 4)), b"$P,7,0120304*53\n"),
    (NoChange(7), b"$N,7*55\n"),
    (Resume(), b"$R*52\n"),
    (PlanRequest(7, 3), b"$Q,7,3*55\n"),
    (PlanFinished(7, 6, "stop"), b"$F,7,6,S*38\n"),
    (PlanFinished(7, 1, "actions_ran_out"), b"$F,7,1,E*29\n"),
    (Stopped("front_stop"), b"$X,F*32\n"),
]


def decode_all(data: bytes) -> tuple[list[Message], Decoder]:
    decoder = Decoder()
    return decoder.feed(data), decoder


@pytest.mark.parametrize("message,frame", GOLDEN)
def test_golden_frames(message: Message, frame: bytes) -> None:
    assert encode(message) == frame
    assert decode_all(frame)[0] == [message]


def test_every_kind_has_a_kind_string() -> None:
    kinds = [message.kind for message, _ in GOLDEN]
    assert kinds[:4] == ["plan", "no_change", "resume", "plan_request"]
    assert kinds[4:] == ["plan_finished", "plan_finished", "stopped"]


uint16 = st.integers(0, 65535)
messages = st.one_of(
    st.builds(
        Plan, uint16, st.lists(st.integers(0, 4), min_size=1, max_size=MAX_PLAN_ACTIONS).map(tuple)
    ),
    st.builds(NoChange, uint16),
    st.just(Resume()),
    st.builds(PlanRequest, uint16, uint16),
    st.builds(PlanFinished, uint16, uint16, st.sampled_from(["stop", "actions_ran_out"])),
    st.just(Stopped("front_stop")),
)


@given(st.lists(messages, max_size=8))
def test_round_trip_of_random_messages(sent: list[Message]) -> None:
    data = b"".join(encode(m) for m in sent)
    assert all(len(encode(m)) <= MAX_FRAME_BYTES for m in sent)
    received, decoder = decode_all(data)
    assert received == sent
    assert sum(decoder.dropped.values()) == 0


@given(st.lists(messages, max_size=4), st.integers(1, 7))
def test_byte_by_byte_feeding_gives_the_same_messages(sent: list[Message], chunk: int) -> None:
    data = b"".join(encode(m) for m in sent)
    decoder = Decoder()
    received = [m for i in range(0, len(data), chunk) for m in decoder.feed(data[i : i + chunk])]
    assert received == sent


# Garbage that looks like frames now and then: '$', '*', '\n', digits, kind letters.
noise = st.binary(max_size=400) | st.lists(
    st.sampled_from([b"$", b"*", b"\n", b"\r", b",", b"P", b"Q", b"7", b"0", b"4F", b"\xff"]),
    max_size=200,
).map(b"".join)


@given(noise)
def test_random_bytes_never_crash_and_never_yield_a_frame_with_a_bad_checksum(
    data: bytes,
) -> None:
    received, _ = decode_all(data)
    for message in received:
        # Every number has one spelling, so a decoded message's frame is in the input.
        assert encode(message).rstrip(b"\n") in data


@given(noise, messages)
def test_a_valid_frame_after_garbage_is_still_decoded(garbage: bytes, message: Message) -> None:
    received, _ = decode_all(garbage + encode(message))
    assert received[-1:] == [message]


@pytest.mark.parametrize(
    "data,reason",
    [
        (b"$N,7*56\n", BAD_CHECKSUM),
        (b"$N,7*5\n", NO_CHECKSUM),
        (b"$N,7\n", NO_CHECKSUM),
        (b"$r*72\n", MALFORMED),  # unknown kind
        (b"$P,7,0125*61\n", MALFORMED),  # action code 5
        (b"$P,7,*67\n", MALFORMED),  # no actions
        (b"$N,07*65\n", MALFORMED),  # not the canonical spelling
        (b"$N,65536*51\n", MALFORMED),  # beyond uint16
        (b"$N,7,1*48\n", MALFORMED),  # one field too many
    ],
)
def test_a_bad_frame_is_dropped_and_counted_with_its_reason(data: bytes, reason: str) -> None:
    received, decoder = decode_all(data)
    assert received == []
    assert decoder.dropped == {reason: 1}
    assert decoder.last_error is not None and decoder.last_error.startswith(reason)


def test_a_new_dollar_resynchronises_and_drops_the_truncated_frame() -> None:
    received, decoder = decode_all(b"$P,7,01" + b"$N,7*55\n")
    assert received == [NoChange(7)]
    assert decoder.dropped == {TRUNCATED: 1}


def test_an_oversize_frame_is_dropped_and_the_next_one_decoded() -> None:
    received, decoder = decode_all(b"$P,1," + b"0" * 2 * MAX_FRAME_BYTES + b"\n$R*52\n")
    assert received == [Resume()]
    assert decoder.dropped == {OVERSIZE: 1}
    assert decoder.skipped_bytes > MAX_FRAME_BYTES  # the rest of the long frame


def test_carriage_return_line_endings_are_accepted() -> None:
    assert decode_all(b"$R*52\r\n")[0] == [Resume()]


def test_lowercase_checksum_digits_are_refused() -> None:
    received, decoder = decode_all(b"$F,7,1,E*29\n".replace(b"*29", b"*2a"))
    assert received == [] and decoder.dropped == {BAD_CHECKSUM: 1}


def test_bytes_between_frames_are_counted() -> None:
    received, decoder = decode_all(b"hello\n$R*52\nxx")
    assert received == [Resume()]
    assert decoder.skipped_bytes == 8


def test_the_longest_plan_fits_the_frame_and_a_longer_one_is_refused() -> None:
    longest = Plan(65535, (4,) * MAX_PLAN_ACTIONS)
    assert len(encode(longest)) + 1 <= MAX_FRAME_BYTES  # room for a '\r' as well
    assert decode_all(encode(longest))[0] == [longest]
    with pytest.raises(ValueError, match=f"longer than the link's {MAX_PLAN_ACTIONS}"):
        encode(Plan(1, (0,) * (MAX_PLAN_ACTIONS + 1)))


@pytest.mark.parametrize(
    "build,match",
    [
        (lambda: Plan(1, ()), "at least one action"),
        (lambda: Plan(1, (0, 5)), r"actions \[5\]"),
        (lambda: Plan(70000, (4,)), "plan_id 70000"),
        (lambda: PlanFinished(1, 0, "done"), "finish reason 'done'"),  # type: ignore[arg-type]
        (lambda: Stopped("tired"), "stop reason 'tired'"),  # type: ignore[arg-type]
    ],
)
def test_messages_refuse_values_the_link_cannot_carry(build: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        build()  # type: ignore[operator]


@given(st.lists(st.integers(0, 4), min_size=1, max_size=20), st.integers(0, 65535))
def test_a_message_round_trips_through_its_log_payload(actions: list[int], plan_id: int) -> None:
    plan = Plan(plan_id, tuple(actions))
    assert from_payload(Plan, json.loads(json.dumps(to_payload(plan)))) == plan
