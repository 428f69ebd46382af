"""The firmware's control core (C) and the Python controller held to the same golden
vectors, and both link decoders fuzzed against each other."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from firmware_vectors import (
    control_scenarios,
    link_cases,
    needs_compiler,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from test_tables import paper_run_config, paper_tables

from mazebot_lab.errors import ConfigError
from mazebot_lab.firmware import build
from mazebot_lab.firmware.build import FirmwareBuildError
from mazebot_lab.firmware.controller import FirmwareController
from mazebot_lab.firmware.link import CoreFrameDecoder, core_encode, core_parse_host
from mazebot_lab.firmware.params import controller_params, params_from_config
from mazebot_lab.firmware.select import Controller, build_controller
from mazebot_lab.firmware.vectors import (
    host_messages,
    output_record,
    params_from_fields,
    sensor_frame,
)
from mazebot_lab.link.codec import (
    HOST_TYPES,
    MAX_BODY,
    Decoder,
    FrameDecoder,
    RawFrame,
    cobs_encode,
    crc16,
    encode,
    parse,
    payload,
)
from mazebot_lab.link.messages import (
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotEvent,
    Stop,
    Stopped,
    WireMessage,
    plan_chunks,
    to_payload,
)
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.robot.frames import SensorFrame
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.plan import PLAN_CAPACITY


@pytest.fixture(scope="module", autouse=True)
def _compiler() -> None:
    needs_compiler()


MAKERS: dict[str, Callable[[ControllerParams], Controller]] = {
    "python": OnboardController,
    "firmware": FirmwareController,
}


@pytest.mark.parametrize("implementation", MAKERS)
@pytest.mark.parametrize("scenario", control_scenarios(), ids=lambda s: s["name"])
def test_each_controller_makes_the_golden_decisions_on_every_tick(
    implementation: str, scenario: dict[str, Any]
) -> None:
    controller = MAKERS[implementation](params_from_fields(scenario["params"]))
    for i, tick in enumerate(scenario["ticks"]):
        inbox = host_messages(tick["inbox"])
        out = controller.step(sensor_frame(tick["frame"]), inbox)
        expected = {k: tick[k] for k in ("out", "outbox", "events")}
        assert output_record(out) == expected, f"{scenario['name']} tick {i}"


def test_the_golden_scenarios_cover_every_operation_and_both_strategies() -> None:
    scenarios = control_scenarios()
    operations = {t["out"][7] for s in scenarios for t in s["ticks"]}
    events = {e[0] for s in scenarios for t in s["ticks"] for e in t["events"]}
    strategies = {s["params"]["strategy"] for s in scenarios}
    assert operations == {op.code for op in Operation}
    assert {0, 1, 2, 3, 4, 5} <= events  # all but a rejected plan
    assert strategies == {0, 1}


def test_a_plan_longer_than_the_buffer_is_rejected_by_both_alike() -> None:
    params = params_from_config(paper_run_config())
    frame = SensorFrame(0.0, (500, 500, 60, 60), (0.0, 20.0, -45.0), 0, 0)
    too_long = Plan(1, (0,) * (PLAN_CAPACITY + 1))
    outs = [build_controller(params, i).step(frame, [too_long]) for i in MAKERS]
    assert outs[0] == outs[1]
    assert [e.type for e in outs[0].events] == ["plan_rejected"]
    assert outs[0].operation == "idle"


@pytest.mark.parametrize("case", link_cases(), ids=lambda c: c["bytes_hex"][:24])
def test_both_decoders_read_the_golden_frames(case: dict[str, Any]) -> None:
    data = bytes.fromhex(case["bytes_hex"])
    decoder = Decoder()
    frames = decoder.feed(data)
    assert [{"seq": f.seq, "kind": f.message.kind, **to_payload(f.message)} for f in frames] == (
        case["messages"]
    )
    assert dict(decoder.dropped) == case["dropped"]
    core = CoreFrameDecoder()
    raw = core.feed_raw(data)
    assert [{"seq": r.seq, "type": r.type, "payload_hex": r.payload.hex()} for r in raw] == (
        case["frames"]
    )
    framing = {k: v for k, v in case["dropped"].items() if k != "malformed"}
    assert dict(core.dropped) == framing
    # The C parses what the robot takes (host types), and agrees with the Python on each.
    for r in raw:
        if r.type in HOST_TYPES:
            assert core_parse_host(r) == parse(r.type, r.payload)


ROBOT_SENDS: list[tuple[int, WireMessage]] = [
    (0, Ack(3, 1)),
    (0, Heartbeat()),
    (0, HelloReply(1, 1, 0, 0xDEADBEEF, 286, 7)),
    (9, PlanRequest(65535, 0)),
    (10, PlanFinished(1, 2, "stop")),
    (11, PlanFinished(1, 2, "actions_ran_out")),
    (255, Stopped("front_stop")),
    (0, RobotEvent(0, (1, -300, 20, 30, 31))),
    (0, RobotEvent(7, (-(2**31), 2**31 - 1))),
    *[(i + 1, c) for i, c in enumerate(plan_chunks(Plan(3, (1,) * 70)))],
    (2, Hello()),
    (4, NoChange(0)),
    (5, Resume()),
    (6, Stop()),
]


@pytest.mark.parametrize("seq,message", ROBOT_SENDS, ids=lambda v: getattr(v, "kind", str(v)))
def test_the_c_encoder_writes_the_python_encoders_bytes(seq: int, message: WireMessage) -> None:
    kind, data = payload(message)
    assert core_encode(seq, kind, data) == encode(seq, message)


def fuzz_bytes(rng: np.random.Generator) -> bytes:
    """Valid frames with a few bytes changed, frames of random types and payloads, noise."""
    valid = [encode(seq, m) for seq, m in ROBOT_SENDS]
    parts = []
    for _ in range(30):
        r = rng.random()
        if r < 0.4:
            frame = bytearray(valid[rng.integers(len(valid))])
            for _ in range(rng.integers(0, 3)):
                frame[rng.integers(len(frame))] = int(rng.integers(0, 256))
            parts.append(bytes(frame))
        elif r < 0.7:
            kind = int(rng.choice([1, 2, 3, 4, 5, 0x10, 0x11, 0x85, 0x7F]))
            body = rng.integers(0, 256, rng.integers(0, 24)).astype(np.uint8).tobytes()
            if kind == 2 and len(body) >= 7:  # a plausible chunk head, random codes
                body = bytes([7, 0, 40, 0, 0, 0, len(body) * 2 - 14]) + bytes(
                    int(b) & 0x44 for b in body[7:]
                )
            head = bytes([len(body), int(rng.integers(0, 256)), kind]) + body
            parts.append(cobs_encode(head + crc16(head).to_bytes(2, "little")) + b"\x00")
        else:
            parts.append(rng.integers(0, 256, rng.integers(0, 400)).astype(np.uint8).tobytes())
    return b"".join(parts)


def test_both_decoders_agree_on_random_and_mutated_bytes_in_bounded_memory() -> None:
    rng = np.random.default_rng(2026)
    frames = parsed = 0
    for _ in range(150):
        data = fuzz_bytes(rng)
        python, core = FrameDecoder(), CoreFrameDecoder()
        # Fed in random pieces: a frame split across reads decodes the same.
        cuts = sorted(rng.integers(0, len(data), 4).tolist())
        for a, b in zip([0, *cuts], [*cuts, len(data)], strict=True):
            got = python.feed_raw(data[a:b])
            assert core.feed_raw(data[a:b]) == got
            frames += len(got)
            assert core.buffered <= MAX_BODY
            for raw in got:
                if raw.type in HOST_TYPES:
                    message = parse(raw.type, raw.payload)
                    assert core_parse_host(raw) == message
                    parsed += message is not None
        assert core.dropped == python.dropped
    assert frames > 1000 and parsed > 300  # the mutations leave many frames whole


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(sorted(HOST_TYPES)), st.binary(max_size=40))
def test_the_c_parser_takes_exactly_the_host_payloads_the_python_one_takes(
    kind: int, data: bytes
) -> None:
    raw = RawFrame(1, kind, data)
    assert core_parse_host(raw) == parse(kind, data)


def test_the_build_hash_follows_the_sources(monkeypatch: pytest.MonkeyPatch) -> None:
    sources = build.core_sources()
    cc = build.compiler()
    changed = dict(sources, **{"mb_border.c": sources["mb_border.c"] + b"\n"})
    assert build.build_hash(sources, cc) == build.build_hash(dict(sources), cc)
    assert build.build_hash(changed, cc) != build.build_hash(sources, cc)


def test_no_c_compiler_is_one_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(
        FirmwareBuildError, match=r"needs a C compiler .* controller.implementation=python"
    ):
        build.compiler()
    monkeypatch.setenv("CC", "no-such-cc")
    with pytest.raises(FirmwareBuildError, match=r"CC 'no-such-cc' is not an executable"):
        build.compiler()


def test_a_source_that_does_not_compile_names_the_compiler_error(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    broken = dict(build.core_sources(), **{"mb_border.c": b"this is not C\n"})
    monkeypatch.setattr(build, "core_sources", lambda: broken)
    monkeypatch.setenv(build.CACHE_ENV, str(tmp_path))
    with pytest.raises(FirmwareBuildError, match=r"did not compile with .*error"):
        build.build_library()
    assert not list(tmp_path.iterdir())  # nothing half-built is left to be loaded


# Readings at the thresholds' edges, and a few no sensor gives (a malformed log may).
TD_NEAR_THRESHOLDS = st.sampled_from(
    [-3, 0, 20, 38, 39, 40, 59, 60, 80, 81, 140, 141, 150, 151, 2000, 70000]
)
FLUX_NEAR_THRESHOLDS = st.sampled_from(
    [-1e9, -800.0, -300.6, -300.4, -299.5, -150.2, -149.5, 20.0, 150.4, 150.6, float("nan")]
)
tick_inputs = st.tuples(
    st.tuples(*[TD_NEAR_THRESHOLDS] * 4),
    st.tuples(st.just(0.0), FLUX_NEAR_THRESHOLDS, FLUX_NEAR_THRESHOLDS),
    st.tuples(st.integers(0, 3), st.integers(0, 3)),
    st.lists(
        st.one_of(
            st.builds(
                Plan,
                st.integers(0, 9),
                st.lists(st.integers(0, 4), min_size=1, max_size=8).map(tuple),
            ),
            st.builds(NoChange, st.integers(0, 9)),
            st.just(Resume()),
        ),
        max_size=2,
    ),
)
switches = st.fixed_dictionaries(
    {
        "strategy": st.integers(0, 1),
        "within_dip": st.integers(0, 1),
        "at_midpoint": st.integers(0, 1),
        "hold_at_borders": st.integers(0, 1),
        "turn_settle_ticks": st.integers(0, 4),
        "turn_settle_quiet_ticks": st.integers(1, 3),
        "min_pulses_between_borders": st.integers(0, 3),
    }
)


@settings(max_examples=40, deadline=None)
@given(switches, st.lists(tick_inputs, max_size=150))
def test_both_controllers_decide_alike_on_any_inputs_and_switches(
    changes: dict[str, Any],
    script: list[tuple[tuple[int, ...], tuple[float, ...], tuple[int, int], list[HostMessage]]],
) -> None:
    params = dataclasses.replace(params_from_config(paper_run_config()), **changes)
    python, core = OnboardController(params), FirmwareController(params)
    enc_left = enc_right = 0
    for td, mag, (step_left, step_right), inbox in script:
        enc_left, enc_right = enc_left + step_left, enc_right + step_right
        frame = SensorFrame(
            0.0, (td[0], td[1], td[2], td[3]), (mag[0], mag[1], mag[2]), enc_left, enc_right
        )
        assert core.step(frame, inbox) == python.step(frame, inbox)


def test_holding_direction_needs_a_kd_duty() -> None:
    config = paper_run_config()
    tables = paper_tables()
    without_kd: dict[Decision, tuple[int, int]] = {
        d: duty for d, duty in tables.duty.items() if d is not Decision.KD
    }
    changed = dataclasses.replace(tables, duty=without_kd)
    with pytest.raises(ConfigError, match=r"hold_at_borders .* has no KD"):
        controller_params(changed, config.localization, config.robot)
    literal = dataclasses.replace(changed, hold_at_borders=False)
    assert controller_params(literal, config.localization, config.robot).linear_duty[0] == (0, 0)
