"""The two robot ends of the link (Python ``RobotLink``, the C ``mb_link_t``) held to the same
bytes, and a session of HostLink and a robot end through lost and corrupted bytes."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from firmware_vectors import needs_compiler
from test_tables import paper_run_config

from mazebot_lab.firmware.link import CoreRobotLink
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.link.channel import ByteChannel
from mazebot_lab.link.codec import Decoder, encode
from mazebot_lab.link.host_link import HostLink, HostTiming
from mazebot_lab.link.messages import (
    ACK_REJECTED,
    PLAN_CHUNK_REJECTED,
    WATCHDOG_CLEAR,
    WATCHDOG_STOP,
    Ack,
    Heartbeat,
    HostMessage,
    NoChange,
    Plan,
    PlanChunk,
    PlanRequest,
    Resume,
    RobotEvent,
    RobotMessage,
    Stop,
    Telemetry,
)
from mazebot_lab.link.robot_link import RobotLink, RobotLinkParams
from mazebot_lab.link.tables_hash import tables_hash
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.robot.frames import STOP, ControlFrame, SensorFrame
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
    link = RobotLinkParams(
        tables_hash=0x1234ABCD, watchdog_ms=700, telemetry_every=(1, 2, 3, 0, 2, 1)[seed]
    )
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


# ------------------------------------------------------------------ the simulated byte link


def test_bytes_leave_at_the_baud_rate_and_arrive_after_the_latency() -> None:
    channel = ByteChannel(9600, 0.02, 0.0, 0.0, np.random.default_rng(0))
    data = encode(1, NoChange(7)) + encode(0, Heartbeat())  # 9 + 7 bytes
    channel.send(data, 0.0)
    byte_s = 10 / 9600
    assert channel.backlog(0.0) == 16 and channel.backlog(8 * byte_s) == 8
    assert channel.deliver(0.02 + 0.5 * byte_s) == b""
    assert channel.deliver(0.02 + 9 * byte_s) == data[:9]
    channel.send(b"\x01\x00", 0.001)  # queued behind the 16 bytes still on the line
    assert channel.deliver(0.02 + 16 * byte_s) == data[9:]
    assert channel.deliver(1.0) == b"\x01\x00"


def test_loss_takes_whole_frames_and_corruption_single_bytes() -> None:
    frame = encode(0, Heartbeat())
    lossy = ByteChannel(9600, 0.0, 0.2, 0.0, np.random.default_rng(1))
    lossy.send(frame * 5000, 0.0)
    got = lossy.deliver(1e6)
    assert len(got) % len(frame) == 0 and 0.77 < len(got) / len(frame) / 5000 < 0.83
    assert lossy.frames_lost == 5000 - len(got) // len(frame)
    noisy = ByteChannel(9600, 0.0, 0.0, 0.01, np.random.default_rng(2))
    noisy.send(bytes(100_000), 0.0)
    flipped = noisy.deliver(1e6)
    assert len(flipped) == 100_000
    assert all(bin(b).count("1") == 1 for b in flipped if b)  # one bit each
    assert 900 < sum(1 for b in flipped if b) == noisy.bytes_corrupted < 1100


@pytest.mark.parametrize("args", [(0, 0.0, 0.0, 0.0), (9600, -1.0, 0.0, 0.0), (9600, 0, 1.5, 0)])
def test_the_byte_link_refuses_settings_out_of_range(args: tuple[int, float, float, float]) -> None:
    with pytest.raises(ValueError, match="link"):
        ByteChannel(*args, np.random.default_rng(0))


# ------------------------------------------------------------------ host and robot ends


def idle_output(outbox: tuple[RobotMessage, ...] = ()) -> TickOutput:
    return TickOutput(STOP, outbox, "idle", 0, None, None, 0, 0, ())


FRAME = ControlFrame((500, 500, 60, 60), (0, 20, -45), 0, 0)


class Session:
    """A host and a Python robot end on two simulated byte links, stepped at 20 Hz."""

    def __init__(self, loss: float, corruption: float, seed: int, **robot: int) -> None:
        rng = np.random.default_rng(seed)
        self.down = ByteChannel(9600, 0.02, loss, corruption, rng)
        self.up = ByteChannel(9600, 0.02, loss, corruption, rng)
        self.host = HostLink(HostTiming(resend_s=0.3, max_resends=0, silence_s=1.0))
        self.robot = RobotLink(RobotLinkParams(tables_hash=77, **robot))
        self.taken: list[HostMessage] = []
        self.heard: list[object] = []
        self.held: list[bool] = []
        self.t_s = 0.0

    def run(
        self, seconds: float, outbox: list[RobotMessage] | None = None, mute: bool = False
    ) -> None:
        for _ in range(round(seconds * 20)):
            t, now_ms = self.t_s, round(self.t_s * 1000)
            self.robot.receive(self.down.deliver(t), now_ms)
            self.taken += self.robot.take()
            self.held.append(self.robot.hold(now_ms))
            sent = tuple(outbox or ())
            outbox = None
            self.up.send(
                self.robot.transmit(idle_output(sent), FRAME, now_ms, self.up.backlog(t)), t
            )
            self.heard += self.host.feed(self.up.deliver(t), t)
            data = self.host.poll(t)
            if not mute:
                self.down.send(data, t)
            self.t_s = round(t + 0.05, 6)


@pytest.mark.parametrize("seed", range(4))
def test_a_long_plan_arrives_once_and_whole_through_a_bad_link(seed: int) -> None:
    s = Session(loss=0.1, corruption=0.01, seed=seed)
    s.host.connect(0.0)
    plan = Plan(5, tuple(i % 5 for i in range(200)))
    s.host.send(plan, 0.0)
    s.host.send(NoChange(5), 0.0)
    s.run(20.0, outbox=[PlanRequest(5, 1)])
    assert s.host.hello is not None
    assert s.host.hello.tables_hash == 77 and s.host.hello.plan_capacity == 286
    assert s.taken == [plan, NoChange(5)]
    assert [m for m in s.heard if isinstance(m, PlanRequest)] == [PlanRequest(5, 1)]
    assert s.host.pending == 0 and s.host.counters["resends"] > 0
    assert sum(s.robot.dropped.values()) + sum(s.host.decoder.dropped.values()) > 0


def test_the_watchdog_stops_the_motors_while_the_host_is_silent() -> None:
    s = Session(loss=0.0, corruption=0.0, seed=0, watchdog_ms=700)
    s.host.connect(0.0)
    s.run(2.0)
    assert not any(s.held)
    s.run(2.0, mute=True)
    assert s.held[-1] and s.held.index(True) > 40  # 0.7 s of silence after the last frame
    s.run(1.0)
    assert not s.held[-1]
    events = [m for m in s.heard if isinstance(m, RobotEvent)]
    assert [e.code for e in events] == [WATCHDOG_STOP, WATCHDOG_CLEAR]
    assert s.robot.counters["watchdog_stops"] == 1
    assert s.host.silent(s.t_s) is False


def test_a_host_stop_holds_the_motors_until_a_resume() -> None:
    s = Session(loss=0.0, corruption=0.0, seed=0)
    s.host.connect(0.0)
    s.run(0.5)
    s.host.send(Stop(), s.t_s)
    s.run(0.5)
    assert s.held[-1]
    s.host.send(Resume(), s.t_s)
    s.run(0.5)
    assert not s.held[-1] and s.taken == [Resume()]


def test_the_host_notices_a_silent_robot() -> None:
    host = HostLink(HostTiming(silence_s=1.0))
    host.connect(0.0)
    assert host.poll(0.0)  # the hello
    assert not host.silent(0.9) and host.silent(1.1)
    assert host.silence_s(2.0) == 2.0


def test_the_host_gives_a_message_up_after_its_resends() -> None:
    host = HostLink(HostTiming(resend_s=0.1, max_resends=3))
    host.send(Plan(1, (0,) * 40), 0.0)
    host.send(Resume(), 0.0)
    sent = [host.poll(i * 0.1) for i in range(5)]
    assert all(sent[:4])
    assert host.counters["resends"] == 3 and host.counters["gave_up"] == 1
    assert "no acknowledgement" in host.failures[0]
    kinds = [m.message.kind for m in host.drain_sent()]
    assert "resume" in kinds and kinds.count("plan_chunk") == 4  # the plan's rest went too


def test_the_host_refuses_a_plan_longer_than_the_robots_buffer() -> None:
    host = HostLink(plan_capacity=286)
    with pytest.raises(ValueError, match="longer than the robot's plan buffer"):
        host.send(Plan(1, (0,) * 287), 0.0)


def test_telemetry_is_thinned_to_the_budget_and_says_how_many_ticks_it_skipped() -> None:
    robot = RobotLink(RobotLinkParams(telemetry_every=1, tx_budget=48))
    # The first tick's hello reply (17 bytes) leaves no room for a telemetry frame (44).
    sent = [robot.transmit(idle_output(), FRAME, 50 * i, 0) for i in range(4)]
    busy = robot.transmit(idle_output((PlanRequest(1, 1),)), FRAME, 200, 10)  # 11 + 44 > 48
    after = robot.transmit(idle_output(), FRAME, 250, 0)
    telemetry = [f.message for f in Decoder().feed(b"".join([*sent, busy, after]))]
    kinds = [m.kind for m in telemetry]
    assert kinds == ["hello_reply"] + ["telemetry"] * 3 + ["plan_request", "telemetry"]
    first, last = telemetry[1], telemetry[-1]
    assert isinstance(first, Telemetry) and first.skipped == 1 and first.tick == 1
    assert isinstance(last, Telemetry) and last.skipped == 1 and last.tick == 5
    assert robot.counters["telemetry_deferred"] == 2
    every_third = RobotLink(RobotLinkParams(telemetry_every=3))
    frames = Decoder().feed(
        b"".join(every_third.transmit(idle_output(), FRAME, 50 * i, 0) for i in range(9))
    )
    assert [f.message.tick for f in frames if isinstance(f.message, Telemetry)] == [2, 5, 8]


def test_a_chunk_out_of_order_is_refused() -> None:
    robot = RobotLink()
    robot.receive(encode(1, PlanChunk(1, 40, 32, (0,) * 8)), 0)
    data = robot.transmit(idle_output(), FRAME, 0, 0)
    replies = [f.message for f in Decoder().feed(data)]
    assert Ack(1, ACK_REJECTED) in replies
    assert RobotEvent(PLAN_CHUNK_REJECTED, (1, 40, 32)) in replies
    assert robot.take() == []


def test_the_c_headers_state_the_same_constants_as_the_python() -> None:
    import re

    from mazebot_lab.link import codec
    from mazebot_lab.link.messages import PROTOCOL_VERSION
    from mazebot_lab.link.robot_link import COUNTS, FIRMWARE_VERSION
    from mazebot_lab.robot.plan import PLAN_CAPACITY

    core = Path(__file__).resolve().parents[1] / "firmware" / "core"
    text = (core / "mb_link.h").read_text() + (core / "mb_codec.h").read_text()
    text += (core / "mb_types.h").read_text()

    def define(name: str) -> int:
        found = re.search(rf"#define {name} (\d+)", text)
        assert found is not None, name
        return int(found.group(1))

    assert (define("MB_FIRMWARE_MAJOR"), define("MB_FIRMWARE_MINOR")) == FIRMWARE_VERSION
    assert define("MB_PROTOCOL_VERSION") == PROTOCOL_VERSION
    assert define("MB_PLAN_CAPACITY") == PLAN_CAPACITY
    assert define("MB_MAX_PAYLOAD") == codec.MAX_PAYLOAD
    assert define("MB_TELEMETRY_BYTES") == codec.TELEMETRY_BYTES
    assert define("MB_CHUNK_ACTIONS") == 32
    enum = re.search(r"enum mb_link_count \{(.*?)\}", text, re.S)
    assert enum is not None
    names = [n.split("=")[0].strip() for n in enum.group(1).split(",") if n.strip()]
    assert [n.removeprefix("MB_LC_").lower() for n in names[:-1]] == list(COUNTS)
    for name, value in re.findall(r"MB_T_(\w+) = (0x[0-9A-F]+)", text):
        assert getattr(codec, name) == int(value, 16), name


# ------------------------------------------------------------------ in the simulator


@pytest.mark.parametrize("implementation", ["python", "firmware"])
def test_a_sim_run_over_a_bad_link_reaches_the_target_and_logs_the_thinning(
    implementation: str, tmp_path: Path
) -> None:
    if implementation == "firmware":
        needs_compiler()
    from settings_probe import ROOT, composed

    from mazebot_lab.backends.sim import drive_sim
    from mazebot_lab.host.route import RoutePlanner
    from mazebot_lab.host.task import resolve_task
    from mazebot_lab.logs.loader import load_log
    from mazebot_lab.logs.recorder import Recorder
    from mazebot_lab.logs.topics import EVENTS, LINK
    from mazebot_lab.maze.load import load_maze
    from mazebot_lab.robot.tables import ControlTables

    cfg = composed(
        [
            "maze=lab1",
            f"controller.implementation={implementation}",
            "backend.link.loss_rate=0.05",
            "backend.link.corruption_rate=0.01",
        ]
    )
    maze = load_maze(cfg.maze, ROOT)
    log = tmp_path / "run.mcap"
    with Recorder(log, {}) as recorder:
        result = drive_sim(
            maze,
            cfg,
            resolve_task(maze, cfg.maze, cfg.task),
            RoutePlanner(maze, cfg.planner, ROOT),
            ControlTables.from_config(cfg.controller),
            np.random.default_rng(0),
            recorder,
        )
    assert result.outcome == "reached_target"
    link = result.link
    assert link["baudrate"] == 9600 and link["tx_budget"] == 48
    assert result.link_lost == sum(
        link[d]["frames_lost"] for d in ("host_to_robot", "robot_to_host")
    )
    assert result.link_lost > 0 and link["robot_to_host"]["bytes_corrupted"] > 0
    assert link["robot"]["telemetry_sent"] > 0 and link["robot"]["telemetry_deferred"] > 0
    # At most what 9600 baud carries in the run's time, each way.
    assert link["robot_to_host"]["bytes"] <= 960 * result.sim_time_s + 48
    topics = load_log(log, [LINK, EVENTS])
    events = topics[EVENTS]
    types = set(events["type"])
    assert {"link_config", "link_stats", "link_lost"} <= types
    config = events[events["type"] == "link_config"]["detail"].iloc[0]
    assert "telemetry every 2 ticks" in config and "48 bytes a tick" in config
    records = topics[LINK]
    telemetry = records[records["kind"] == "telemetry"]
    assert len(telemetry) > 0
    skipped = telemetry["payload_skipped"].tolist()
    assert set(skipped) >= {1} and max(skipped) >= 2  # every 2nd tick, and some deferred
    plans = records[(records["kind"] == "plan") & (records["direction"] == "host_to_robot")]
    assert len(plans) >= 1  # the plan as the controller took it, once, whole


@pytest.mark.usefixtures("_compiler")
def test_both_robot_ends_agree_on_adversarial_host_frames() -> None:
    """Frames with good CRCs but any type, sequence number and payload (chunks out of
    order, repeats, plans too long, stops), and raw noise: the same bytes back, always."""
    from mazebot_lab.link.codec import HOST_TYPES, cobs_encode, crc16

    rng = np.random.default_rng(7)
    params = RobotLinkParams(tables_hash=5, watchdog_ms=300, telemetry_every=1)
    ends: list[RobotLink | CoreRobotLink] = [RobotLink(params), CoreRobotLink(params)]
    controller = OnboardController(params_from_config(paper_run_config()))
    types = sorted(HOST_TYPES | {0x82, 0x7F})
    for tick in range(3000):
        data = bytearray()
        for _ in range(int(rng.integers(0, 4))):
            if rng.random() < 0.1:
                data += rng.integers(0, 256, int(rng.integers(1, 30))).astype(np.uint8).tobytes()
                continue
            kind = int(rng.choice(types))
            if kind == 0x02 and rng.random() < 0.8:
                count = int(rng.integers(1, 33))
                total = int(rng.choice([count, 40, 64, 287, 300]))
                offset = int(rng.choice([0, 0, 32, count]))
                codes = [*rng.integers(0, 5, count).tolist(), 0]
                packed = bytes(codes[i] | codes[i + 1] << 4 for i in range(0, count, 2))
                body = bytes([1, 0, total & 255, total >> 8, offset & 255, offset >> 8, count])
                payload = body + packed
            else:
                payload = rng.integers(0, 256, int(rng.integers(0, 4))).astype(np.uint8).tobytes()
            seq = int(rng.choice([0, 1, 2, 3, int(rng.integers(0, 256))]))
            head = bytes([len(payload), seq, kind]) + payload
            data += cobs_encode(head + crc16(head).to_bytes(2, "little")) + b"\x00"
        now_ms = 50 * tick + int(rng.integers(0, 2)) * 400 * (tick % 50 == 0)
        for end in ends:
            end.receive(bytes(data), now_ms)
        inboxes = [end.take() for end in ends]
        assert inboxes[0] == inboxes[1], f"tick {tick}"
        frame = SensorFrame(now_ms / 1000, (500, 500, 60, 60), (0.0, 20.0, -45.0), tick, tick)
        out = controller.step(frame, inboxes[0])
        assert ends[0].hold(now_ms) == ends[1].hold(now_ms)
        sent = [end.transmit(out, ControlFrame.of(frame), now_ms, tick % 40) for end in ends]
        assert sent[0] == sent[1], f"tick {tick}"
    assert ends[0].counters == ends[1].counters
    assert ends[0].counters["rejected"] > 0 and ends[0].counters["duplicates"] > 0
