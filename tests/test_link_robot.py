"""The two robot ends of the link (Python ``RobotLink``, the C ``mb_link_t``) held to the same
bytes, and a session of HostLink and a robot end through lost and corrupted bytes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from firmware_vectors import needs_compiler
from test_tables import paper_run_config

from mazebot_lab.firmware.link import CoreRobotLink
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.link.codec import Decoder, encode
from mazebot_lab.link.host_link import HostLink, HostTiming
from mazebot_lab.link.messages import (
    WATCHDOG_CLEAR,
    WATCHDOG_STOP,
    HelloReply,
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotEvent,
    Stop,
    Telemetry,
)
from mazebot_lab.link.robot_link import RobotLink, RobotLinkParams
from mazebot_lab.link.tables_hash import tables_hash
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.robot.frames import ControlFrame, SensorFrame
from mazebot_lab.robot.supervisor import TickOutput


def corrupt(data: bytes, rng: np.random.Generator, rate: float) -> bytes:
    out = bytearray(data)
    for i in range(len(out)):
        if rng.random() < rate:
            out[i] ^= 1 << int(rng.integers(8))
    return bytes(out)


def session(
    robot_ends: list[RobotLink | CoreRobotLink],
    seed: int,
    ticks: int,
    corruption: float,
    silences: tuple[tuple[int, int], ...] = (),
) -> list[bytes]:
    """A host, the robot ends fed the same bytes and the same controller outputs; the robot
    ends' bytes of every tick (asserted equal across them)."""
    rng = np.random.default_rng(seed)
    params = params_from_config(paper_run_config())
    controller = OnboardController(params)
    host = HostLink(HostTiming(resend_s=0.3))
    host.connect(0.0)
    enc = [0, 0]
    plan_id = 0
    sent: list[bytes] = []
    for tick in range(ticks):
        now_ms = 50 * tick
        t_s = now_ms / 1000
        r = rng.random()
        if r < 0.03:
            plan_id += 1
            n = int(rng.integers(1, 120))
            host.send(Plan(plan_id, tuple(int(a) for a in rng.integers(0, 5, n))), t_s)
        elif r < 0.05:
            host.send(NoChange(plan_id), t_s)
        elif r < 0.06:
            host.send(Resume(), t_s)
        elif r < 0.065:
            host.send(Stop(), t_s)
        down = host.poll(t_s)
        if any(a <= tick < b for a, b in silences):
            down = b""
        down = corrupt(down, rng, corruption)
        for end in robot_ends:
            end.receive(down, now_ms)
        inboxes = [end.take() for end in robot_ends]
        assert all(i == inboxes[0] for i in inboxes), f"tick {tick}: {inboxes}"
        enc[0] += int(rng.integers(0, 3))
        enc[1] += int(rng.integers(0, 3))
        td = tuple(int(v) for v in rng.choice([20, 40, 60, 100, 500, 2000], 4))
        frame = SensorFrame(t_s, td, (0.0, float(rng.integers(-400, 50)), -45.0), *enc)  # type: ignore[arg-type]
        out = controller.step(frame, inboxes[0])
        holds = [end.hold(now_ms) for end in robot_ends]
        assert all(h == holds[0] for h in holds), f"tick {tick}"
        backlog = int(rng.integers(0, 40))
        ups = [end.transmit(out, ControlFrame.of(frame), now_ms, backlog) for end in robot_ends]
        assert all(u == ups[0] for u in ups), f"tick {tick}: {ups}"
        sent.append(ups[0])
        host.feed(corrupt(ups[0], rng, corruption), t_s)
    counters = [dict(end.counters) for end in robot_ends]
    assert all(c == counters[0] for c in counters)
    return sent


@pytest.fixture(scope="module")
def _compiler() -> None:
    needs_compiler()


@pytest.mark.usefixtures("_compiler")
@pytest.mark.parametrize("seed", range(6))
def test_the_python_and_c_robot_ends_send_the_same_bytes(seed: int) -> None:
    link = RobotLinkParams(tables_hash=0x1234ABCD, watchdog_ms=700, telemetry_every=(1, 2, 3, 0, 2, 1)[seed])
    corruption = (0.0, 0.002, 0.01, 0.03, 0.0, 0.05)[seed]
    sent = session(
        [RobotLink(link), CoreRobotLink(link)], seed, 1500, corruption, ((300, 340), (900, 960))
    )
    assert sum(len(s) for s in sent) > 3000


@pytest.mark.usefixtures("_compiler")
def test_the_c_tables_hash_is_the_hosts() -> None:
    import ctypes

    from mazebot_lab.firmware.controller import core_library
    from mazebot_lab.firmware.structs import to_struct

    params = params_from_config(paper_run_config())
    for p in (params, replace(params, y_below_uT=-250), replace(params, strategy=1)):
        c = to_struct(p)
        assert core_library().params_hash(ctypes.byref(c)) == tables_hash(p)
    assert tables_hash(params) != tables_hash(replace(params, front_stop_us=61))
