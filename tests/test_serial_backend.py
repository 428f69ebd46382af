"""backend=serial: the port, the handshake, and whole runs against the robot stand-in (the
simulated world, the onboard controller and the robot's end of the link on a socket://),
with the link's faults: corrupted bytes, dropped frames, a hang-up, a host that stops
answering, a robot that falls silent, a robot that restarts."""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import serial  # type: ignore[import-untyped]
from composed import compose_run
from subprocesses import python_m

from mazebot_lab.backends.serial import (
    ABORT_SEQS,
    STOP_GRACE_S,
    RobotIdentity,
    SerialResult,
    SerialSession,
    SessionSettings,
    expected_identity,
    identity_mismatch,
    new_session,
    run_session,
)
from mazebot_lab.backends.serial_port import (
    PortClosed,
    PySerialPort,
    SerialLinkError,
    open_port,
)
from mazebot_lab.backends.standin import LinkFaults, RobotStandIn
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import BadInputError
from mazebot_lab.host.plan_server import PlanServer
from mazebot_lab.host.pose_source import SimulatedPoseSource
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task, resolve_task
from mazebot_lab.link.codec import FRAMING_DROPS, encode
from mazebot_lab.link.host_link import HostLink, HostTiming
from mazebot_lab.link.messages import PROTOCOL_VERSION, Heartbeat, HelloReply, Stop
from mazebot_lab.logs.loader import load_log
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.runner import run

REPO = Path(__file__).resolve().parents[1]
SPEED = 8.0  # the stand-in's and the host's clock, times real time
WALL_LIMIT_S = 60.0  # a test run that has not ended by then hangs: fail


# --------------------------------------------------------------------------- the port


def test_loop_url_opens_reads_nothing_then_what_was_written() -> None:
    port = open_port("loop://", 9600, attempts=1, retry_delay_s=0.0)
    assert port.read() == b""
    port.write(b"\x01\x02\x00")
    assert port.read() == b"\x01\x02\x00"
    port.close()
    with pytest.raises(PortClosed):
        port.read()


def test_a_missing_device_is_tried_again_then_named_in_one_line() -> None:
    sleeps: list[float] = []
    with pytest.raises(SerialLinkError) as error:
        open_port("/dev/no-such-robot", 9600, attempts=3, retry_delay_s=0.5, sleep=sleeps.append)
    assert sleeps == [0.5, 0.5]
    message = str(error.value)
    assert "/dev/no-such-robot" in message and "3 attempts" in message
    assert "\n" not in message


def test_an_open_that_hangs_is_given_up_after_the_timeout() -> None:
    import threading

    release = threading.Event()

    def hangs(url: str, baudrate: int) -> serial.SerialBase:
        release.wait(10)  # an RFCOMM connect to a robot that is off
        raise serial.SerialException("gone")

    started = time.monotonic()
    with pytest.raises(SerialLinkError, match=r"did not open within 0\.2 s"):
        open_port("/dev/rfcomm0", 9600, attempts=3, retry_delay_s=0.0, timeout_s=0.2, opener=hangs)
    assert time.monotonic() - started < 1.0  # not three attempts of it, nor the 10 s
    release.set()


def test_an_unknown_url_scheme_is_bad_input() -> None:
    with pytest.raises(SerialLinkError, match="nosuch://x"):
        open_port("nosuch://x", 9600, attempts=2, retry_delay_s=0.0)


def test_a_socket_that_closes_is_a_closed_port() -> None:
    import socket

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = open_port(f"socket://127.0.0.1:{server.getsockname()[1]}", 9600, 1, 0.0)
    conn, _ = server.accept()
    conn.sendall(b"abc")
    deadline = time.monotonic() + 5
    got = b""
    while got != b"abc" and time.monotonic() < deadline:
        got += port.read()
    assert got == b"abc"
    conn.close()
    server.close()
    with pytest.raises(PortClosed):
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            port.read()
            time.sleep(0.01)


# --------------------------------------------------------------------------- handshake


def _reply(**changes: int) -> HelloReply:
    fields = {
        "protocol": PROTOCOL_VERSION,
        "firmware_major": 1,
        "firmware_minor": 0,
        "tables_hash": 0x12345678,
        "plan_capacity": 200,
    }
    fields.update(changes)
    return HelloReply(**fields)


EXPECTED = RobotIdentity(PROTOCOL_VERSION, (1, 0), 0x12345678)


def test_identity_matches() -> None:
    assert identity_mismatch(_reply(), EXPECTED) is None


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"tables_hash": 0x0BADF00D}, "tables hash 0x0badf00d differs from the host's 0x12345678"),
        ({"firmware_minor": 3}, "firmware 1.3, the host expects 1.0"),
        ({"protocol": PROTOCOL_VERSION + 1}, "link protocol"),
    ],
)
def test_identity_mismatch_says_what_differs(change: dict[str, int], words: str) -> None:
    message = identity_mismatch(_reply(**change), EXPECTED)
    assert message is not None and words in message


class ScriptedPort:
    """A port whose incoming bytes the test supplies; it keeps what the host wrote."""

    name = "scripted://"

    def __init__(self) -> None:
        self.incoming = bytearray()
        self.written = bytearray()
        self.closed = False

    def read(self) -> bytes:
        data, self.incoming = bytes(self.incoming), bytearray()
        return data

    def write(self, data: bytes) -> None:
        self.written += data

    def close(self) -> None:
        self.closed = True


@pytest.fixture(scope="module")
def lab1() -> tuple[RunConfig, Maze, Task, ControlTables]:
    cfg = compose_run(["maze=lab1", "backend=serial", "backend.port=null"])
    maze = load_maze(cfg.maze, REPO)
    return (
        cfg,
        maze,
        resolve_task(maze, cfg.maze, cfg.task),
        ControlTables.from_config(cfg.controller),
    )


def _session(
    setup: tuple[RunConfig, Maze, Task, ControlTables],
    port: object,
    expected: RobotIdentity,
    settings: SessionSettings | None = None,
    timing: HostTiming | None = None,
) -> SerialSession:
    cfg, maze, task, _ = setup
    planner = RoutePlanner(maze, cfg.planner, REPO)
    server = PlanServer(planner, task.target)
    pose = SimulatedPoseSource(
        lambda: _start_pose(task), cfg.sensors.camera, np.random.default_rng(0)
    )
    return SerialSession(
        port,  # type: ignore[arg-type]
        HostLink(timing or HostTiming()),
        server,
        task,
        pose,
        expected,
        settings or SessionSettings(connect_timeout_s=1.0, connect_attempts=2),
    )


def _start_pose(task: Task) -> object:
    from mazebot_lab.geometry import Pose, cell_centre_m

    x, y = cell_centre_m(task.start)
    return Pose(x, y, task.heading.theta_rad)


def test_a_robot_with_other_tables_is_refused_naming_both_hashes(lab1) -> None:  # type: ignore[no-untyped-def]
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED)
    assert session.step(0.0)
    assert port.written  # the hello went out
    port.incoming += encode(0, _reply(tables_hash=0xDEADBEEF))
    with pytest.raises(SerialLinkError, match="0xdeadbeef differs from the host's 0x12345678"):
        session.step(0.1)


def test_the_plan_goes_out_after_a_matching_handshake(lab1) -> None:  # type: ignore[no-untyped-def]
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED)
    session.step(0.0)
    port.written.clear()
    port.incoming += encode(0, _reply())
    session.step(0.1)
    assert session.state == "running"
    assert session.server.plans  # the first plan, now on its way as chunks
    assert len(port.written) > 0


def test_no_handshake_reply_is_retried_then_a_one_line_error(lab1) -> None:  # type: ignore[no-untyped-def]
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED)
    t = 0.0
    with pytest.raises(SerialLinkError, match=r"no handshake reply .*\(2 attempts of 1.0 s\)"):
        while t < 10:
            session.step(t)
            t += 0.05
    assert 1.9 < t < 2.2


def test_noise_on_the_port_is_no_handshake_and_no_crash(lab1) -> None:  # type: ignore[no-untyped-def]
    """A robot at the wrong baud rate sends garbage: the handshake fails in one line."""
    rng = np.random.default_rng(7)
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED)
    t = 0.0
    with pytest.raises(SerialLinkError, match="no handshake reply"):
        while t < 10:
            port.incoming += rng.integers(0, 256, 48, dtype=np.uint8).tobytes()
            session.step(t)
            t += 0.05
    assert session.link.counters["bytes_in"] > 1000


def test_noise_after_the_handshake_ends_the_run_silent_with_a_stop_sent(lab1) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(8)
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED, timing=HostTiming(silence_s=1.0))
    session.step(0.0)
    port.incoming += encode(0, _reply())
    t = 0.05
    while session.step(t) and t < 30:
        port.incoming += rng.integers(0, 256, 48, dtype=np.uint8).tobytes()
        t += 0.05
    assert session.done and session.result.outcome == "link_silent"
    assert 1.0 < session.result.duration_s < 1.0 + STOP_GRACE_S + 0.2
    assert port.closed
    sent = HostLink().decoder.feed(bytes(port.written))
    assert any(isinstance(frame.message, Stop) for frame in sent)


def test_a_plan_the_robot_never_acknowledges_ends_the_run_lost(lab1) -> None:  # type: ignore[no-untyped-def]
    """A robot that is alive (heartbeats) but never takes the plan: the resends are given
    up and the run ends, it does not wait for its time limit."""
    port = ScriptedPort()
    session = _session(lab1, port, EXPECTED)
    session.step(0.0)
    port.incoming += encode(0, _reply())
    t = 0.05
    while session.step(t) and t < 60:
        port.incoming += encode(0, Heartbeat())
        t += 0.05
    assert session.result.outcome == "lost", session.result.detail
    assert "did not reach the robot" in session.result.detail
    resend_s, resends = HostTiming().resend_s, HostTiming().max_resends
    assert resend_s * resends < session.result.duration_s < resend_s * (resends + 2) + STOP_GRACE_S


def test_telemetry_is_stamped_by_the_robots_ticks_never_after_it_arrived(lab1) -> None:  # type: ignore[no-untyped-def]
    session = _session(lab1, ScriptedPort(), EXPECTED)
    # every other tick sent; they arrive in bursts of three, 0.35 s late at first, then
    # 0.05 s late, then (a stall) 2 s late; the tick counter wraps on the way
    ticks = [(65500 + 2 * k) % 65536 for k in range(30)]
    sensed = [0.1 * k for k in range(30)]
    lateness = [0.35] * 6 + [0.05] * 12 + [2.0] * 12
    arrivals = [sensed[3 * (k // 3) + 2] + lateness[k] for k in range(30)]
    stamps = [session._tick_time(tick, t) for tick, t in zip(ticks, arrivals, strict=True)]
    assert all(b > a for a, b in itertools.pairwise(stamps))
    # (frames of a first burst, stamped before a later one placed the ticks, keep their
    # order by a microsecond each)
    assert all(s <= t + 1e-5 for s, t in zip(stamps, arrivals, strict=True))
    # the last frame of the first quick burst places the ticks: from the next burst on
    # (until the stall) each frame is stamped at its sensing time + the least lateness
    steady = stamps[9:18]
    assert np.allclose(np.diff(steady), 0.1)
    assert np.allclose(np.array(steady) - sensed[9:18], 0.05)


def test_loop_url_hears_only_itself_and_fails_the_handshake(lab1) -> None:  # type: ignore[no-untyped-def]
    port = open_port("loop://", 9600, 1, 0.0)
    session = _session(
        lab1, port, EXPECTED, SessionSettings(connect_timeout_s=0.5, connect_attempts=1)
    )
    t = 0.0
    with pytest.raises(SerialLinkError, match="no handshake reply from the robot on loop://"):
        while t < 5:
            session.step(t)
            t += 0.05
    assert session.link.counters["wrong_direction"] > 0  # its own hello came back


# --------------------------------------------------------------------------- runs on the stand-in


class Rig:
    """A stand-in robot and the host's session on its socket://, on one scaled clock."""

    def __init__(
        self,
        tmp_path: Path,
        overrides: list[str],
        faults: LinkFaults | None = None,
        record: bool = True,
    ) -> None:
        self.cfg = compose_run(["backend=serial", "backend.port=null", *overrides])
        cfg = self.cfg
        self.maze = load_maze(cfg.maze, REPO)
        self.task = resolve_task(self.maze, cfg.maze, cfg.task)
        tables = ControlTables.from_config(cfg.controller)
        planner = RoutePlanner(self.maze, cfg.planner, REPO)
        expected = expected_identity(tables, cfg)
        rng = np.random.default_rng(cfg.seed)
        world_rng, camera_rng = rng.spawn(2)
        self.standin = RobotStandIn(
            self.maze, cfg, self.task, tables, expected.tables_hash, world_rng, SPEED, faults
        ).start()
        self.log = tmp_path / "run.mcap"
        self.recorder = Recorder(self.log, {}) if record else None
        if self.recorder is not None:
            self.recorder.write_maze(self.maze)
        self.port: PySerialPort = open_port(self.standin.url, 9600, 3, 0.1)
        self.session = new_session(
            cfg,
            self.task,
            planner,
            self.port,
            self.standin.pose_source(camera_rng),
            expected,
            self.recorder,
        )
        self._wall0 = time.monotonic()

    def now(self) -> float:
        return (time.monotonic() - self._wall0) * SPEED

    def drive(
        self, hook: Callable[[float, Rig], None] | None = None, after_s: float = 0.0
    ) -> SerialResult:
        """Step the session to its end; ``hook`` is called each pass; then let the
        stand-in run ``after_s`` more (scaled) seconds, to see what the robot does."""
        wall_end = time.monotonic() + WALL_LIMIT_S
        try:
            while self.session.step(self.now()):
                assert time.monotonic() < wall_end, "the session did not end"
                if hook is not None:
                    hook(self.now(), self)
                time.sleep(0.002)
            end = time.monotonic() + after_s / SPEED
            while time.monotonic() < end:
                time.sleep(0.01)
        finally:
            self.standin.stop()
            if self.recorder is not None:
                self.recorder.close()
            self.port.close()
        assert self.standin.error is None, self.standin.error
        return self.session.result

    def truth_cell(self) -> tuple[int, int]:
        from mazebot_lab.geometry import nearest_cell

        pose = self.standin.sim.truth()
        return nearest_cell(pose.x_m, pose.y_m)


QUIET = ["backend.link.silence_s=6"]  # a loaded machine does not end a run by silence


def test_a_lab_run_on_the_stand_in_reaches_its_target(tmp_path: Path) -> None:
    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive()
    assert result.outcome == "reached_target", result.detail
    assert result.final_cell == rig.task.target == rig.truth_cell()
    assert result.frames > 100 and result.plan_requests > 0 and result.border_detections > 0
    assert not rig.standin.sim.collisions
    assert not any(result.link.get(reason) for reason in FRAMING_DROPS)  # a clean link


def test_a_run_through_the_cli_pipeline_keeps_the_sim_runs_topics(tmp_path: Path) -> None:
    """runner.run with backend=serial backend.standin=true: the stand-in serves the port; the
    log holds the simulated run's topics but the ground truth's."""
    overrides = ["maze=lab3", f"backend.standin_speed={SPEED}", "backend.link.silence_s=6"]
    cfg = compose_run(["backend=serial", "backend.port=null", "backend.standin=true", *overrides])
    summary = run(cfg, tmp_path / "serial", REPO, show_maze=False)
    assert summary.outcome == "reached_target", summary.reason
    assert summary.extra["standin"]["final_cell"] == summary.target == summary.final_cell
    assert summary.frames > 100 and summary.plan_requests and summary.planned_cells
    sim_cfg = compose_run(["maze=lab3", "backend.max_sim_time_s=3"])
    run(sim_cfg, tmp_path / "sim", REPO, show_maze=False)
    serial_log = load_log(tmp_path / "serial" / "run.mcap")
    sim_log = load_log(tmp_path / "sim" / "run.mcap")
    truth_only = {"/truth/pose", "/scene/trail"}  # drawn from the true pose
    assert set(sim_log) - truth_only <= set(serial_log)
    assert not truth_only & set(serial_log)
    for topic in (
        "/sensors/reflectance",
        "/sensors/magnetometer",
        "/sensors/encoders",
        "/control/state",
    ):
        assert list(serial_log[topic].columns) == list(sim_log[topic].columns), topic
    assert (tmp_path / "serial" / "trajectory.png").is_file()


def test_corrupted_bytes_and_dropped_frames_are_survived(tmp_path: Path) -> None:
    # about 60 frames go to the robot: at 15 % some are surely lost (0.85 ** 60 < 1e-4)
    faults = LinkFaults(corrupt_rate=0.002, drop_rate=0.15)
    rig = Rig(tmp_path, ["maze=lab1", *QUIET], faults)
    result = rig.drive()
    mangled = rig.standin.mangled
    assert mangled["dropped_frames_to_robot"] > 0 and mangled["dropped_frames_to_host"] > 0
    assert mangled["corrupted_bytes_to_host"] > 0
    assert result.outcome == "reached_target", result.detail
    assert result.final_cell == rig.task.target == rig.truth_cell()
    assert result.link["resends"] > 0  # lost plan frames (or their acks) were sent again
    assert sum(result.link.get(reason, 0) for reason in FRAMING_DROPS) > 0  # bad ones dropped


def test_a_hang_up_mid_run_ends_disconnected_and_the_robot_stops(tmp_path: Path) -> None:
    def hang_up(t_s: float, rig: Rig) -> None:
        if t_s > 6 and not rig.standin.hung_up:
            rig.standin.hang_up()

    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive(hang_up, after_s=4)
    assert result.outcome == "disconnected", result.detail
    assert not rig.standin.moving and rig.standin.held_ticks > 0  # its watchdog held it
    log = load_log(rig.log)
    assert len(log["/sensors/reflectance"]) == result.frames > 20  # all received, kept
    assert log["/events"]["type"].iloc[-1] == "run_end"


def test_a_host_that_stops_answering_is_stopped_by_the_robots_watchdog(tmp_path: Path) -> None:
    def go_quiet(t_s: float, rig: Rig) -> None:
        if t_s > 6:
            rig.port.write = lambda data: None  # type: ignore[method-assign]

    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive(go_quiet, after_s=1)
    assert result.outcome == "link_silent", result.detail
    assert "watchdog" in result.detail
    assert not rig.standin.moving and rig.standin.held_ticks > 0
    events = load_log(rig.log)["/events"]
    assert "watchdog_stop" in set(events["type"])


def test_a_robot_that_falls_silent_is_sent_a_stop(tmp_path: Path) -> None:
    def mute(t_s: float, rig: Rig) -> None:
        if t_s > 6:
            rig.standin.mute = True

    rig = Rig(tmp_path, ["maze=lab1", "backend.link.silence_s=2"])
    result = rig.drive(mute, after_s=1)
    assert result.outcome == "link_silent", result.detail
    assert "nothing heard from the robot" in result.detail
    assert not rig.standin.moving  # it heard the stop


def test_a_robot_reset_at_a_cell_centre_is_handshaken_again_and_the_run_goes_on(
    tmp_path: Path,
) -> None:
    def reset(t_s: float, rig: Rig) -> None:
        turning = rig.standin.last_operation == "change_orientation"
        if t_s > 6 and turning and not rig.standin.resets:
            rig.standin.reset_robot()

    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive(reset)
    assert rig.standin.resets == 1
    assert result.robot_resets == 1
    assert result.outcome == "reached_target", result.detail
    assert result.final_cell == rig.task.target == rig.truth_cell()
    events = load_log(rig.log)["/events"]
    assert list(events["type"]).count("handshake") == 1  # the reset's reply is the answer
    assert "robot_reset" in set(events["type"]) and result.replans >= 1


def test_a_robot_reset_mid_corridor_ends_with_an_outcome_and_the_robot_standing(
    tmp_path: Path,
) -> None:
    """Reset between two cells the fresh controller starts from where it stands, off the
    centre: the run goes on from a new plan and ends however that goes, recorded."""

    def reset(t_s: float, rig: Rig) -> None:
        linear = rig.standin.last_operation in ("exit_cell", "enter_cell")
        if t_s > 6 and linear and not rig.standin.resets:
            rig.standin.reset_robot()

    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive(reset, after_s=1)
    assert rig.standin.resets == 1 and result.robot_resets == 1
    assert result.outcome in ("reached_target", "front_stop", "lost", "timeout"), result.detail
    assert not rig.standin.moving
    log = load_log(rig.log)
    assert len(log["/sensors/reflectance"]) == result.frames
    plans = log["/link"].query("kind == 'plan_chunk' and direction == 'host_to_robot'")
    assert plans.index.max() > log["/events"].query("type == 'robot_reset'").index.min()


def test_one_reset_too_many_ends_the_run_robot_reset(tmp_path: Path) -> None:
    def reset(t_s: float, rig: Rig) -> None:
        if t_s > 6 and not rig.standin.resets:
            rig.standin.reset_robot()

    rig = Rig(tmp_path, ["maze=lab1", "backend.max_robot_resets=0", *QUIET])
    result = rig.drive(reset, after_s=1)
    assert result.outcome == "robot_reset", result.detail
    assert not rig.standin.moving


def test_the_frames_the_host_wrote_are_logged_with_their_sequence_numbers(tmp_path: Path) -> None:
    """Every host frame on /link carries its frame_seq, the end's two stops past what is in
    flight (ABORT_SEQS) too, and an ack's own seq (the robot's frame it answers) beside it."""
    rig = Rig(tmp_path, ["maze=lab1", "backend.max_sim_time_s=8", *QUIET])
    result = rig.drive(lambda t_s, rig: None, after_s=1)
    assert result.outcome == "timeout", result.detail  # a run cut short: the host stops it
    link = load_log(rig.log)["/link"]
    host = link[link["direction"] == "host_to_robot"]
    assert host["payload_frame_seq"].notna().all()
    stops = host[host["kind"] == "stop"]
    assert set(ABORT_SEQS) <= set(stops["payload_frame_seq"].tolist())
    acks = host[host["kind"] == "ack"]
    assert (acks["payload_frame_seq"] == 0).all() and (acks["payload_seq"] > 0).all()


def test_an_interrupted_run_stops_the_robot_past_what_is_in_flight(tmp_path: Path) -> None:
    def interrupt(t_s: float, rig: Rig) -> None:
        if t_s > 6 and rig.standin.moving:
            rig.session.abort(rig.now())

    rig = Rig(tmp_path, ["maze=lab1", *QUIET])
    result = rig.drive(interrupt, after_s=0.5)  # well inside the robot's 2 s watchdog
    assert result.outcome == "interrupted"
    assert not rig.standin.moving and rig.standin.robot_link.counters["frames_in"] > 0


def test_a_stand_in_with_other_tables_is_refused_end_to_end(tmp_path: Path) -> None:
    cfg = compose_run(["backend=serial", "backend.port=null", "maze=lab1"])
    maze = load_maze(cfg.maze, REPO)
    task = resolve_task(maze, cfg.maze, cfg.task)
    tables = ControlTables.from_config(cfg.controller)
    expected = expected_identity(tables, cfg)
    other = expected.tables_hash ^ 0x1
    rng = np.random.default_rng(0)
    with RobotStandIn(maze, cfg, task, tables, other, rng, SPEED) as standin:
        port = open_port(standin.url, 9600, 3, 0.1)
        planner = RoutePlanner(maze, cfg.planner, REPO)
        session = new_session(cfg, task, planner, port, standin.pose_source(rng), expected, None)
        wall0 = time.monotonic()
        with pytest.raises(SerialLinkError, match=f"0x{other:08x} differs from the host's"):
            run_session(session, clock=lambda: (time.monotonic() - wall0) * SPEED)
        assert not standin.moving and not session.server.plans  # no plan went down


def test_the_serial_backend_without_a_port_is_a_one_line_error(tmp_path: Path) -> None:
    cfg = compose_run(["backend=serial", "backend.port=null", "maze=lab1"])
    with pytest.raises(SerialLinkError, match=r"backend\.port=/dev/rfcomm0"):
        run(cfg, tmp_path, REPO, show_maze=False)


def test_a_real_robot_run_needs_a_camera(tmp_path: Path) -> None:
    cfg = compose_run(["backend=serial", "backend.port=loop://", "maze=lab1"])
    with pytest.raises(BadInputError, match=r"camera\.source"):
        run(cfg, tmp_path, REPO, show_maze=False)


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        (["backend.port=/dev/rfcomm0"], "camera.source=device:N"),
        (["backend.standin=true"], "backend.standin=true serves its own port"),
        (["backend.port=null", "backend.connect_attempts=0"], "backend.connect_attempts=0"),
    ],
)
def test_the_command_line_exits_2_with_one_error_line(
    overrides: list[str], words: str, tmp_path: Path
) -> None:
    proc = python_m(
        "mazebot_lab", "backend=serial", "maze=lab1", f"hydra.run.dir={tmp_path}", *overrides
    )
    assert proc.returncode == 2, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and words in errors[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_device_path_works_and_its_hang_up_is_a_closed_port() -> None:
    """A pseudo-terminal stands for /dev/rfcomm0: pyserial opens the device path, bytes
    cross both ways, and the far end closing is PortClosed."""
    import os

    master, slave = os.openpty()
    port = open_port(os.ttyname(slave), 9600, 1, 0.0)
    os.close(slave)
    try:
        os.write(master, b"\x05\x00")
        deadline = time.monotonic() + 5
        got = b""
        while got != b"\x05\x00" and time.monotonic() < deadline:
            got += port.read()
        assert got == b"\x05\x00"
        port.write(b"\x07\x00")
        assert os.read(master, 16) == b"\x07\x00"
    finally:
        os.close(master)
    with pytest.raises(PortClosed):
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            port.read()
            time.sleep(0.01)


# --------------------------------------------------------------------------- pose sources


def test_the_simulated_pose_source_reads_once_per_camera_period() -> None:
    from mazebot_lab.geometry import Pose

    cfg = compose_run(["sensors.camera.rate_hz=10"]).sensors.camera
    source = SimulatedPoseSource(lambda: Pose(0.1, 0.2, 0.0), cfg, np.random.default_rng(0))
    times = [i * 0.01 for i in range(100)]  # 1 s polled at 100 Hz
    readings = [r for r in (source.latest(t) for t in times) if r is not None]
    assert len(readings) == 10
    assert all(abs(r.pose.x_m - 0.1) < 0.02 and r.cell == (0, 1) for r in readings)


def test_the_rendered_pose_source_hands_each_frame_out_once() -> None:
    from mazebot_lab.geometry import Pose
    from mazebot_lab.host.pose_source import RenderedPoseSource
    from mazebot_lab.sim.camera import CameraReading

    seen: list[float] = []

    def see(t_s: float, truth: Pose) -> CameraReading | None:
        seen.append(t_s)
        time.sleep(0.02)  # rendering takes a while
        return CameraReading(t_s, truth, (0, 0))

    source = RenderedPoseSource(lambda: Pose(0.09, 0.09, 0.0), see, interval_s=0.05)
    try:
        deadline = time.monotonic() + 5
        first = None
        while first is None and time.monotonic() < deadline:
            first = source.latest(1.5)
        assert first is not None and first.t_s == 1.5  # stamped with the caller's time
        assert source.latest(1.6) is None  # the same frame is not handed out twice
        time.sleep(0.2)
        assert source.latest(1.7) is not None
    finally:
        source.close()
    assert 2 <= len(seen) <= 8  # about one frame per interval, not a busy loop


def test_a_robot_on_a_socket_with_a_video_for_its_camera(tmp_path: Path) -> None:
    """The real robot's path: backend.port=socket://... (a stand-in serves it) and
    camera.source=FILE (a video of the robot leaving its start cell northwards): the camera's
    poses come from the video into the log, the plan goes down, and the run ends with an
    outcome however the video and the robot disagree once the video is over."""
    import cv2

    from mazebot_lab.camera.render import KitRenderer
    from mazebot_lab.geometry import Pose

    lens = ["camera.width_px=640", "camera.height_px=480", "camera.focal_px=500"]
    base = ["maze=lab1", "task.heading=N", "backend.max_sim_time_s=12", *lens, *QUIET]
    cfg0 = compose_run(["backend=serial", "backend.port=null", *base])
    maze = load_maze(cfg0.maze, REPO)
    body = (cfg0.robot.body_length_m, cfg0.robot.body_width_m, cfg0.robot.body_height_m)
    renderer = KitRenderer(maze, cfg0.camera, body)
    video = tmp_path / "camera.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter.fourcc(*"MJPG"), 20, (640, 480), False)
    rng = np.random.default_rng(3)
    for k in range(30):
        writer.write(renderer.render(Pose(0.092, 0.092 + 0.006 * k, math.pi / 2), rng))
    writer.release()
    task = resolve_task(maze, cfg0.maze, cfg0.task)
    tables = ControlTables.from_config(cfg0.controller)
    expected = expected_identity(tables, cfg0)
    standin = RobotStandIn(
        maze, cfg0, task, tables, expected.tables_hash, np.random.default_rng(0), 1.0
    )
    with standin:
        cfg = compose_run(
            ["backend=serial", f"backend.port={standin.url}", f"camera.source={video}", *base]
        )
        summary = run(cfg, tmp_path / "run", REPO, show_maze=False)
    assert summary.outcome in ("reached_target", "lost", "timeout", "front_stop"), summary.reason
    assert standin.connected and summary.frames > 20
    camera = load_log(tmp_path / "run" / "run.mcap")["/camera/pose"]
    assert 5 <= len(camera) <= 30  # from the video's 30 frames
    assert camera["y_m"].max() < 0.092 + 0.006 * 30 + 0.02  # where the video shows it


# --------------------------------------------------------------------------- its settings

SERIAL_SETTINGS = {
    "backend.connect_timeout_s": 2.5,
    "backend.connect_attempts": 4,
    "backend.max_robot_resets": 3,
}


def test_each_serial_setting_reaches_the_session() -> None:
    """backend=serial's own numeric keys (tests/test_dead_settings.py's SERIAL_ONLY): each
    moves the session's limit it names; the tests above show each limit acting."""
    from mazebot_lab.backends.serial import session_settings

    base = session_settings(compose_run(["backend=serial"]))
    for key, value in SERIAL_SETTINGS.items():
        moved = session_settings(compose_run(["backend=serial", f"{key}={value}"]))
        name = key.removeprefix("backend.")
        assert getattr(moved, name) == value != getattr(base, name), key
    limit = session_settings(compose_run(["backend=serial", "backend.max_sim_time_s=42"]))
    assert limit.max_time_s == 42 != base.max_time_s


def test_the_retry_delay_spaces_the_attempts_to_open() -> None:
    sleeps: list[float] = []
    cfg = compose_run(
        ["backend=serial", "backend.retry_delay_s=0.25", "backend.connect_attempts=2"]
    )
    with pytest.raises(SerialLinkError):
        open_port(
            "/dev/no-such-robot",
            cfg.backend.baudrate,
            cfg.backend.connect_attempts,
            cfg.backend.retry_delay_s,
            sleep=sleeps.append,
        )
    assert sleeps == [0.25]


def test_the_stand_ins_speed_sets_both_clocks(tmp_path: Path) -> None:
    """standin_speed: the same lab run at twice the speed takes about half the wall time
    for the same robot time."""
    walls = {}
    for speed in (4.0, 8.0):
        cfg = compose_run(
            [
                "backend=serial",
                "backend.port=null",
                "backend.standin=true",
                f"backend.standin_speed={speed}",
                "maze=lab1",
                "backend.max_sim_time_s=12",
                *QUIET,
            ]
        )
        summary = run(cfg, tmp_path / str(speed), REPO, show_maze=False)
        assert summary.outcome == "timeout" and 12 <= summary.sim_time_s < 12 + STOP_GRACE_S + 1
        walls[speed] = summary.wall_time_s
    assert walls[8.0] < 0.8 * walls[4.0]
