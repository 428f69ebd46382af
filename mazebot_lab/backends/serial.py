"""The robot over its serial link: handshake, plan, plan requests, telemetry, a safe stop.

The controller runs on the robot; the host (this module) opens the port, checks in the
handshake that the robot runs the firmware and tables of the host's composed config, sends
the plan, answers each plan request through the high-level control (``PlanServer``) with the
pose its pose source reports, and records what the robot reports into the run's MCAP log
under the topics of a simulated run (no ``/truth/pose``).

``SerialSession`` is the host's loop, sans clock: ``step(t_s)`` reads what the port holds,
feeds the link, answers, writes, and returns False once the run is over. The real robot
steps it on the wall clock (``drive_serial``); the simavr backend steps the same session in
simulated time against the firmware's pty. The run ends with an outcome:

- ``reached_target``, ``front_stop``, ``lost``, ``timeout`` as in a simulated run (the
  target is judged by the camera's cell, the only one known);
- ``disconnected``: the port went away (the robot's watchdog stops it: nothing is heard);
- ``link_silent``: nothing heard from the robot for ``backend.link.silence_s``, or the
  robot reported that its watchdog stopped it (it heard nothing from the host);
- ``robot_reset``: the robot restarted more often than ``backend.max_robot_resets``.

Every end but a disconnect sends the robot a stop and waits a moment for its acknowledgement.
A robot that is not the configured one (protocol, firmware version, tables hash) or does not
answer the handshake is a ``SerialLinkError`` (exit status 2), naming what differs.
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mazebot_lab.backends.serial_port import Port, PortClosed, SerialLinkError, open_port
from mazebot_lab.backends.standin import LinkFaults, RobotStandIn
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import controller_params
from mazebot_lab.geometry import Cell, Pose, cell_centre_m, nearest_cell
from mazebot_lab.host.plan_server import PlanServer
from mazebot_lab.host.pose_source import PoseSource, camera_pose_source
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task
from mazebot_lab.link.codec import encode
from mazebot_lab.link.host_link import HostLink
from mazebot_lab.link.messages import (
    LINK_EVENTS,
    PROTOCOL_VERSION,
    WATCHDOG_STOP,
    HelloReply,
    HostCommand,
    PlanFinished,
    PlanRequest,
    RobotEvent,
    Stop,
    Stopped,
    Telemetry,
    WireMessage,
    to_payload,
)
from mazebot_lab.link.robot_link import FIRMWARE_VERSION
from mazebot_lab.link.settings import describe, host_timing
from mazebot_lab.link.tables_hash import tables_hash
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import CAMERA_POSE
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.actions import DECISIONS
from mazebot_lab.robot.events import ControllerEvent, EventCode, event_detail
from mazebot_lab.robot.frames import MotorCommand, SensorFrame
from mazebot_lab.robot.operation import OPERATIONS
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.run_progress import PROGRESS_LOGGER
from mazebot_lab.summary import Summary

progress_log = logging.getLogger(PROGRESS_LOGGER)

ROBOT_TO_HOST, HOST_TO_ROBOT = "robot_to_host", "host_to_robot"
NO_DECISION = 255
TICK_MODULUS = 65536
# A telemetry tick this far below the previous one is a restart, not a wrap of the counter.
TICK_WRAP_SLACK = 1024
HELLO_ECHO_S = 1.0  # a second handshake reply this soon after the first is no restart
STOP_GRACE_S = 2.0
TICK_LAG_S = 1.0  # telemetry stamped this far behind its arrival is re-anchored to it
ABORT_SEQS = (254, 255)  # after the end: how long to wait for the stop's acknowledgement


@dataclass(frozen=True)
class RobotIdentity:
    """What the host's config expects the robot to run."""

    protocol: int
    firmware: tuple[int, int]
    tables_hash: int


@dataclass(frozen=True)
class SessionSettings:
    """The session's limits (``backend.*``, ``task.max_replans``)."""

    connect_timeout_s: float = 5.0  # per handshake attempt
    connect_attempts: int = 3
    max_time_s: float = 600.0
    max_robot_resets: int = 1
    max_replans: int = 10
    stop_grace_s: float = STOP_GRACE_S

    def __post_init__(self) -> None:
        for name in ("connect_timeout_s", "max_time_s"):
            if not getattr(self, name) > 0:
                raise SerialLinkError(f"backend.{name}={getattr(self, name)} must be > 0")
        if self.connect_attempts < 1:
            raise SerialLinkError(
                f"backend.connect_attempts={self.connect_attempts} must be at least 1"
            )
        if self.max_robot_resets < 0:
            raise SerialLinkError(f"backend.max_robot_resets={self.max_robot_resets} is < 0")


@dataclass
class SerialResult:
    """How a session went: the fields the summary takes, and the link's counts."""

    outcome: str = "timeout"
    detail: str = ""
    duration_s: float = 0.0
    final_cell: Cell | None = None
    frames: int = 0  # telemetry frames received (each a sensor frame recorded)
    skipped_ticks: int = 0  # control ticks the robot did not send (thinned telemetry)
    plan_requests: int = 0
    border_detections: int = 0
    replans: int = 0
    robot_resets: int = 0
    camera_readings: int = 0
    trajectory: list[Pose] = field(default_factory=list)  # the camera's poses
    plans: list[list[Cell]] = field(default_factory=list)
    link: dict[str, int] = field(default_factory=dict)
    robot: HelloReply | None = None


def identity_mismatch(reply: HelloReply, expected: RobotIdentity) -> str | None:
    """What differs between the robot's handshake reply and the host's config, or None."""
    if reply.protocol != expected.protocol:
        return (
            f"the robot speaks link protocol {reply.protocol}, the host {expected.protocol}: "
            "flash firmware of this mazebot_lab version (make -C firmware flash)"
        )
    robot_fw = (reply.firmware_major, reply.firmware_minor)
    if robot_fw != expected.firmware:
        return (
            f"the robot runs firmware {robot_fw[0]}.{robot_fw[1]}, the host expects "
            f"{expected.firmware[0]}.{expected.firmware[1]}: flash this version's firmware "
            "(make -C firmware flash)"
        )
    if reply.tables_hash != expected.tables_hash:
        return (
            f"the robot's tables hash 0x{reply.tables_hash:08x} differs from the host's "
            f"0x{expected.tables_hash:08x} (the controller and localization config): flash "
            "the firmware built from this config (make -C firmware flash) or run with the "
            "config it was built from"
        )
    return None


def _ns(t_s: float) -> int:
    return max(0, round(t_s * 1e9))


class SerialSession:
    """The host's end of one run on a robot, stepped by the caller's clock."""

    def __init__(
        self,
        port: Port,
        link: HostLink,
        server: PlanServer,
        task: Task,
        pose_source: PoseSource,
        expected: RobotIdentity,
        settings: SessionSettings,
        recorder: Recorder | None = None,
        loop_rate_hz: float = 20.0,
    ) -> None:
        self.port = port
        self.link = link
        self.server = server
        self.task = task
        self.pose_source = pose_source
        self.expected = expected
        self.settings = settings
        self.recorder = recorder
        self.loop_rate_hz = loop_rate_hz
        self.result = SerialResult()
        self.state = "start"  # start -> handshake -> running -> stopping -> done
        self._t0_s: float | None = None
        self._attempt = 0
        self._attempt_deadline_s = 0.0
        self._stop_deadline_s = 0.0
        x_m, y_m = cell_centre_m(task.start)
        self.camera = Pose(x_m, y_m, task.heading.theta_rad)  # until the camera sees it
        self._last_tick: int | None = None
        # the robot's ticks on the host's clock: when its tick 0 was, the ticks counted
        # since the first frame, the last tick, the last time given
        self._tick_origin_s: float | None = None
        self._ticks = 0
        self._tick_last = 0
        self._tick_t_s = -1.0
        self._awaiting_hello = False  # a hello of ours waits for its reply
        self._handshake_s = 0.0
        self._failures_seen = 0  # of link.failures, recorded
        self._counters: Counter[str] = Counter()

    # ------------------------------------------------------------------ the loop

    @property
    def done(self) -> bool:
        return self.state == "done"

    def step(self, t_s: float) -> bool:
        """One pass at time ``t_s``; False once the run is over.

        ``t_s`` is the caller's clock in seconds from the run's start (the wall clock on the
        robot, simulated time under simavr): the log's time, and what
        ``backend.max_sim_time_s`` limits. It must not go back.
        """
        if self.state == "done":
            return False
        if self._t0_s is None:
            self._t0_s = t_s
            self._begin_handshake(t_s)
        rel_s = t_s  # the log's time: the caller's clock, from 0 (sim time under simavr)
        try:
            data = self.port.read()
        except PortClosed as exc:
            self._finish_now("disconnected", f"the port went away: {exc}", rel_s)
            return False
        for message in self.link.feed(data, rel_s):
            self._on_message(message, rel_s)
            if self.state == "done":
                return False
        self._watch_pose(rel_s)
        self._check_limits(rel_s)
        self._flush(rel_s)
        return self.state != "done"

    def _t_ns(self, rel_s: float) -> int:
        return _ns(rel_s)

    def _flush(self, rel_s: float) -> None:
        if self.state == "done":
            return
        data = self.link.poll(rel_s)
        for sent in self.link.drain_sent():
            if self.recorder is not None:
                # every frame written, resends too (they crossed the link again); the
                # payload is the message's fields and the frame's sequence number, as on a
                # simulated run's /link
                self.recorder.write_link_message(
                    self._t_ns(rel_s), HOST_TO_ROBOT, sent.message, sent.seq
                )
        try:
            self.port.write(data)
        except PortClosed as exc:
            self._finish_now("disconnected", f"the port went away: {exc}", rel_s)
            return
        if self.state == "stopping" and (self.link.pending == 0 or rel_s >= self._stop_deadline_s):
            if self.link.pending:
                self._counters["stop_unacknowledged"] += 1
            self._close(rel_s)

    # ------------------------------------------------------------------ handshake

    def _begin_handshake(self, rel_s: float) -> None:
        self.state = "handshake"
        self._attempt += 1
        self._attempt_deadline_s = rel_s + self.settings.connect_timeout_s
        self._awaiting_hello = True
        self.link.connect(rel_s)

    def _on_hello(self, reply: HelloReply, rel_s: float) -> None:
        if self.recorder is not None:
            self.recorder.write_link_message(self._t_ns(rel_s), ROBOT_TO_HOST, reply)
        mismatch = identity_mismatch(reply, self.expected)
        if mismatch is not None:
            self._write_event(rel_s, "handshake_failed", mismatch)
            raise SerialLinkError(mismatch)
        self.result.robot = reply
        awaited, self._awaiting_hello = self._awaiting_hello, False
        if self.state == "handshake":
            self._handshake_s = rel_s
            self._write_event(
                rel_s,
                "handshake",
                f"firmware {reply.firmware_major}.{reply.firmware_minor}, tables "
                f"0x{reply.tables_hash:08x}, plan buffer {reply.plan_capacity}",
            )
            self.state = "running"
            if not self.server.plans:
                self._send(self.server.first_plan(self.task.start, self.task.heading), rel_s)
                self._write_event(rel_s, "plan", f"initial plan {self.server.current.route.cells}")
            return
        # A robot switched on just before the host connected announces itself and then
        # answers the host's hello too: a second reply that soon is no restart.
        if not awaited and rel_s - self._handshake_s > HELLO_ECHO_S:
            self._robot_reset(rel_s, "the robot announced itself again")

    def _robot_reset(self, rel_s: float, why: str) -> None:
        """The robot restarted: handshake again and replan from where the camera sees it."""
        self.result.robot_resets += 1
        self._last_tick = None
        self._tick_origin_s = None
        self._write_event(rel_s, "robot_reset", why)
        if self.result.robot_resets > self.settings.max_robot_resets:
            self._end(
                "robot_reset",
                f"the robot restarted {self.result.robot_resets} times ({why})",
                rel_s,
            )
            return
        self._handshake_s = rel_s
        self._awaiting_hello = True
        self.link.connect(rel_s)
        plan = self.server.restart(self.camera, f"robot reset in {list(self._camera_cell())}")
        self._write_event(rel_s, "replan", self.server.current.reason)
        if plan is None:
            self._end("lost", self.server.failure or "no plan after the reset", rel_s)
            return
        self._send(plan, rel_s)

    # ------------------------------------------------------------------ messages in

    def _on_message(self, message: WireMessage, rel_s: float) -> None:
        if isinstance(message, HelloReply):
            self._on_hello(message, rel_s)
            return
        if self.state == "handshake":
            # the robot talks, but the handshake has not been answered: keep what it says
            self._counters["before_handshake"] += 1
        if isinstance(message, Telemetry):
            self._on_telemetry(message, rel_s)
            return
        if self.recorder is not None:
            self.recorder.write_link_message(self._t_ns(rel_s), ROBOT_TO_HOST, message)
        if isinstance(message, RobotEvent):
            self._on_event(message, rel_s)
        elif self.state != "running":
            return
        elif isinstance(message, PlanRequest):
            self._on_plan_request(message, rel_s)
        elif isinstance(message, Stopped):
            self._end("front_stop", "a front sensor read below the threshold", rel_s, stop=False)
        elif isinstance(message, PlanFinished):
            self._on_finished(message, rel_s)

    def _on_telemetry(self, tm: Telemetry, rel_s: float) -> None:
        last = self._last_tick
        went_back = last is not None and last - TICK_MODULUS + TICK_WRAP_SLACK < tm.tick < last
        if went_back and self.state == "running":
            self._robot_reset(rel_s, f"its tick counter went back from {last} to {tm.tick}")
        self._last_tick = tm.tick
        self.result.frames += 1
        self.result.skipped_ticks += tm.skipped
        t_s = self._tick_time(tm.tick, rel_s)
        if self.recorder is None:
            return
        t_ns = self._t_ns(t_s)
        self.recorder.write_link(
            t_ns, ROBOT_TO_HOST, tm.kind, {"tick": tm.tick, "skipped": tm.skipped}
        )
        frame = SensorFrame(
            t_s, tm.td_us, (float(tm.mag_uT[0]), float(tm.mag_uT[1]), float(tm.mag_uT[2])),
            tm.enc_left, tm.enc_right,
        )  # fmt: skip
        self.recorder.write_frame(t_ns, frame, (tm.enc_left_since_reset, tm.enc_right_since_reset))
        operation = OPERATIONS[tm.operation].value if tm.operation < len(OPERATIONS) else "?"
        decision = DECISIONS[tm.decision].value if tm.decision < len(DECISIONS) else None
        self.recorder.write_control_state(
            t_ns,
            operation,
            tm.action_index,
            tm.action_code,
            decision,
            MotorCommand(tm.duty_left, tm.duty_right, tm.dir_left, tm.dir_right),
        )

    def _tick_time(self, tick: int, rel_s: float) -> float:
        """When the robot sensed the frame of ``tick``, on the host's clock.

        Its ticks are ``1 / loop_rate_hz`` apart from the robot's start, placed on the
        host's clock by the earliest arrival seen (a frame cannot be sensed after it
        arrived), and moved up when one falls more than TICK_LAG_S behind its arrival (a
        robot whose clock runs slow, or a stall). So the telemetry keeps its spacing and its
        order, and each frame has a time of its own."""
        if self._tick_origin_s is None:
            self._ticks = 0
        else:
            self._ticks += (tick - self._tick_last) % TICK_MODULUS
        self._tick_last = tick
        start_s = rel_s - self._ticks / self.loop_rate_hz  # this frame, if it just came
        origin_s = self._tick_origin_s
        if origin_s is None or not 0.0 <= start_s - origin_s <= TICK_LAG_S:
            self._tick_origin_s = origin_s = start_s
        t_s = max(origin_s + self._ticks / self.loop_rate_hz, self._tick_t_s + 1e-6)
        self._tick_t_s = t_s
        return t_s

    def _on_event(self, event: RobotEvent, rel_s: float) -> None:
        if event.code in LINK_EVENTS:
            kind = LINK_EVENTS[event.code]
            detail = ", ".join(map(str, event.args))
            if event.code == WATCHDOG_STOP:
                silence_ms = event.args[0] if event.args else "?"
                detail = f"the robot heard nothing from the host for {silence_ms} ms"
            self._write_event(rel_s, kind, detail)
            if event.code == WATCHDOG_STOP and self.state == "running":
                self._end("link_silent", f"{detail}: its watchdog stopped the motors", rel_s)
            return
        try:
            code = EventCode(event.code)
            controller_event = ControllerEvent(code, event.args)
            kind, detail = controller_event.type, event_detail(controller_event)
        except (ValueError, IndexError):
            kind, detail = f"event_{event.code}", f"arguments {list(event.args)}"
        if kind == "border_detected":
            self.result.border_detections += 1
        self._write_event(rel_s, kind, detail)

    def _on_plan_request(self, request: PlanRequest, rel_s: float) -> None:
        self.result.plan_requests += 1
        before = self.server.replans
        answer = self.server.answer(request, self.camera)
        if self.server.replans > before:
            self._write_event(rel_s, "replan", self.server.current.reason)
        if answer is not None:
            self._send(answer, rel_s)
        elif self.server.failure is not None:
            self._end("lost", self.server.failure, rel_s)
            return
        if self.server.replans > self.settings.max_replans:
            self._end(
                "lost",
                f"{self.server.replans} replans: the host cannot mend the disagreement",
                rel_s,
            )

    def _on_finished(self, message: PlanFinished, rel_s: float) -> None:
        cell = self._camera_cell()
        if cell == self.server.target and message.reason == "stop":
            self._write_event(rel_s, "target_reached", str(list(cell)))
            self._end("reached_target", "", rel_s, stop=False)
        elif self.server.replans >= self.settings.max_replans:
            self._end("lost", f"stopped in {list(cell)} after {self.server.replans} replans", rel_s)
        else:
            plan = self.server.restart(self.camera, f"stopped in {list(cell)}, not at target")
            self._write_event(rel_s, "replan", self.server.current.reason)
            if plan is None:
                self._end("lost", self.server.failure or f"no plan from {list(cell)}", rel_s)
            else:
                self._send(plan, rel_s)

    # ------------------------------------------------------------------ pose, limits

    def _camera_cell(self) -> Cell:
        return nearest_cell(self.camera.x_m, self.camera.y_m)

    def _watch_pose(self, rel_s: float) -> None:
        reading = self.pose_source.latest(rel_s)
        if reading is None:
            return
        self.camera = reading.pose
        self.result.camera_readings += 1
        self.result.trajectory.append(reading.pose)
        if self.recorder is not None:
            self.recorder.write_pose(self._t_ns(rel_s), reading.pose, reading.cell, CAMERA_POSE)
        if self.state == "running":
            self.server.update_target(rel_s, reading.cell)

    def _check_limits(self, rel_s: float) -> None:
        if self.state == "handshake" and rel_s >= self._attempt_deadline_s:
            if self._attempt >= self.settings.connect_attempts:
                raise SerialLinkError(
                    f"no handshake reply from the robot on {self.port.name} "
                    f"({self._attempt} attempts of {self.settings.connect_timeout_s} s): is it "
                    "switched on, flashed, and its HC-05 at "
                    "9600 baud? (docs/real_robot.md)"
                )
            self._write_event(rel_s, "handshake_retry", f"attempt {self._attempt + 1}")
            self._begin_handshake(rel_s)
            return
        for failure in self.link.failures[self._failures_seen :]:
            self._failures_seen += 1
            self._write_event(rel_s, "link_failure", failure)
            if self.state == "running" and "PlanChunk" in failure:
                self._end("lost", f"the plan did not reach the robot: {failure}", rel_s)
        if self.state != "running":
            return
        if self.link.silent(rel_s):
            self._end(
                "link_silent",
                f"nothing heard from the robot for {self.link.silence_s(rel_s):.1f} s "
                f"(the limit: {self.link.timing.silence_s:g} s)",
                rel_s,
            )
        elif rel_s >= self.settings.max_time_s:
            self._end("timeout", f"not done after {self.settings.max_time_s:g} s", rel_s)

    # ------------------------------------------------------------------ out, end

    def _send(self, command: HostCommand, rel_s: float) -> None:
        try:
            self.link.send(command, rel_s)
        except ValueError as exc:  # a plan longer than the robot's buffer
            self._end("lost", str(exc), rel_s)

    def _write_event(self, rel_s: float, kind: str, detail: str) -> None:
        if self.recorder is not None:
            self.recorder.write_event(self._t_ns(rel_s), kind, detail)

    def _end(self, outcome: str, detail: str, rel_s: float, stop: bool = True) -> None:
        """The run is over: send the robot a stop (unless it stands already), then close."""
        if self.state in ("stopping", "done"):
            return
        self.result.outcome, self.result.detail = outcome, detail
        self._write_event(rel_s, "run_end", f"{outcome}" + (f": {detail}" if detail else ""))
        self.state = "stopping"
        self._stop_deadline_s = rel_s + self.settings.stop_grace_s
        if stop:
            try:
                self._stop_now(rel_s)
            except PortClosed as exc:
                self._finish_now(outcome, f"{detail}; the port went away: {exc}", rel_s)
                return
            self.link.send(Stop(), rel_s)  # and one sent reliably, once the link is free

    def _finish_now(self, outcome: str, detail: str, rel_s: float) -> None:
        if self.state not in ("stopping", "done"):
            self.result.outcome, self.result.detail = outcome, detail
            self._write_event(rel_s, "run_end", f"{outcome}: {detail}")
        elif self.state == "stopping":
            self._counters["stop_unacknowledged"] += 1
        self._close(rel_s)

    def abort(self, t_s: float) -> None:
        """Stop the robot now and close, recording nothing more (the run was interrupted
        and its log is closed): one stop frame, written at once, best effort."""
        if self.state == "done":
            return
        self.recorder = None
        rel_s = t_s
        if self.result.outcome == "timeout" and self.state != "stopping":
            self.result.outcome, self.result.detail = "interrupted", "stopped by a signal"
        with contextlib.suppress(PortClosed):
            self._stop_now(rel_s)
        self._close(rel_s)

    def _stop_now(self, rel_s: float) -> None:
        """Write a stop at once, past whatever the link has in flight (a plan chunk the
        robot does not acknowledge would hold a queued stop back): two stops with the top
        two sequence numbers, so at least one differs from the last the robot took (it
        drops a repeat). PortClosed when the port is gone."""
        for seq in ABORT_SEQS:  # frames the host wrote: with their sequence numbers
            if self.recorder is not None:
                self.recorder.write_link_message(self._t_ns(rel_s), HOST_TO_ROBOT, Stop(), seq)
        self.port.write(b"".join(encode(seq, Stop()) for seq in ABORT_SEQS))

    def _close(self, rel_s: float) -> None:
        self.state = "done"
        result = self.result
        result.duration_s = rel_s
        result.final_cell = self._camera_cell()
        result.replans = self.server.replans
        result.plans = [p.route.cells for p in self.server.plans]
        counts: Counter[str] = Counter(self.link.counters)
        counts.update(self.link.decoder.dropped)
        counts.update(self._counters)
        counts["robot_resets"] = result.robot_resets
        result.link = dict(sorted(counts.items()))
        self.port.close()


def run_session(
    session: SerialSession,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
    period_s: float = 0.01,
) -> SerialResult:
    """Step ``session`` on ``clock`` until it is over (the real robot's wall clock)."""
    progress_every_s = 5.0
    next_progress = clock() + progress_every_s
    try:
        while session.step(clock()):
            sleep(period_s)
            now = clock()
            if now >= next_progress:
                next_progress = now + progress_every_s
                progress_log.info(
                    "  ... %s, camera cell %s, %d frames",
                    session.state,
                    list(nearest_cell(session.camera.x_m, session.camera.y_m)),
                    session.result.frames,
                )
    except BaseException:  # a signal (the log is closed) or a fault: stop the robot first
        session.abort(clock())
        raise
    return session.result


# --------------------------------------------------------------------------- a run


@dataclass
class SerialRun:
    """A finished run on the robot (or its stand-in): the session's result, and what the
    stand-in knows that a real run cannot (its ground truth)."""

    result: SerialResult
    standin: dict[str, object] | None = None


def expected_identity(tables: ControlTables, cfg: RunConfig) -> RobotIdentity:
    """The robot the host's composed config expects: this version's firmware and protocol,
    and the hash of the tables the firmware would be built with from this config."""
    params = controller_params(tables, cfg.localization, cfg.robot)
    return RobotIdentity(PROTOCOL_VERSION, FIRMWARE_VERSION, tables_hash(params))


def session_settings(cfg: RunConfig) -> SessionSettings:
    b = cfg.backend
    return SessionSettings(
        connect_timeout_s=b.connect_timeout_s,
        connect_attempts=b.connect_attempts,
        max_time_s=b.max_sim_time_s,
        max_robot_resets=b.max_robot_resets,
        max_replans=cfg.task.max_replans,
    )


def new_session(
    cfg: RunConfig,
    task: Task,
    planner: RoutePlanner,
    port: Port,
    pose_source: PoseSource,
    expected: RobotIdentity,
    recorder: Recorder | None,
) -> SerialSession:
    """The host's session for a run of ``cfg`` on the robot behind ``port``."""
    server = PlanServer(
        planner,
        task.target,
        list(cfg.task.target_changes),
        cell_tolerance_m=cfg.sensors.camera.cell_tolerance_m,
    )
    link = HostLink(host_timing(cfg))
    return SerialSession(
        port,
        link,
        server,
        task,
        pose_source,
        expected,
        session_settings(cfg),
        recorder,
        cfg.controller.loop_rate_hz,
    )


def drive_serial(
    maze: Maze,
    cfg: RunConfig,
    task: Task,
    planner: RoutePlanner,
    tables: ControlTables,
    rng: np.random.Generator,
    recorder: Recorder | None,
) -> SerialRun:
    """Run on the robot at ``backend.port`` (or on the stand-in) until it is over."""
    backend = cfg.backend
    expected = expected_identity(tables, cfg)
    standin: RobotStandIn | None = None
    speed = 1.0
    if backend.standin:
        if backend.port is not None:
            raise SerialLinkError(
                f"backend.standin=true serves its own port: drop backend.port={backend.port!r} "
                "(backend.port=null)"
            )
        speed = backend.standin_speed
        world_rng, camera_rng = rng.spawn(2)
        # the simulated link's loss and corruption rates act on the stand-in's bytes
        faults = LinkFaults(
            corrupt_rate=backend.link.corruption_rate, drop_rate=backend.link.loss_rate
        )
        standin = RobotStandIn(
            maze, cfg, task, tables, expected.tables_hash, world_rng, speed, faults
        ).start()
        pose_source: PoseSource = standin.pose_source(camera_rng)
        url = standin.url
    else:
        if not backend.port:
            raise SerialLinkError(
                "backend=serial needs the robot's port: backend.port=/dev/rfcomm0 (or COM5, "
                "/dev/cu.HC-05-DevB, socket://HOST:PORT), or backend.standin=true"
            )
        url = backend.port
        pose_source = camera_pose_source(cfg, maze)
    try:
        port = open_port(
            url,
            backend.baudrate,
            backend.connect_attempts,
            backend.retry_delay_s,
            backend.connect_timeout_s,
        )
        if recorder is not None:
            if standin is not None:
                link_words = f"the robot stand-in on {url}: {describe(cfg)}"
            else:
                link_words = (
                    f"{url} at {backend.baudrate} baud; the robot's telemetry rate and "
                    "watchdog are those its firmware was built with (generated/tables.h)"
                )
            recorder.write_event(0, "link_config", link_words)
            recorder.write_maze(maze)
            recorder.write_robot_model(
                (cfg.robot.body_length_m, cfg.robot.body_width_m, cfg.robot.body_height_m)
            )
        session = new_session(cfg, task, planner, port, pose_source, expected, recorder)
        wall0 = time.monotonic()
        try:
            result = run_session(
                session,
                clock=lambda: (time.monotonic() - wall0) * speed,
                period_s=min(0.01, 0.01 / speed),
            )
        finally:
            port.close()
    finally:
        pose_source.close()
        if standin is not None:
            standin.stop()
    if standin is not None and standin.error is not None:
        raise RuntimeError(f"the robot stand-in failed: {standin.error}")
    return SerialRun(result, None if standin is None else standin_report(standin))


def standin_report(standin: RobotStandIn) -> dict[str, object]:
    """The stand-in's ground truth after a run: where the robot really ended, and how."""
    truth = standin.sim.truth()
    return {
        "final_cell": list(nearest_cell(truth.x_m, truth.y_m)),
        "collisions": len(standin.sim.collisions),
        "ticks": standin.ticks,
        "sim_time_s": round(standin.t_s, 6),
        "resets": standin.resets,
        "held_ticks": standin.held_ticks,
        "moving_at_end": standin.moving,
        "error": standin.error,
        **standin.mangled,
    }


def fill_summary(
    summary: Summary, run: SerialRun, maze: Maze, task: Task, run_dir: Path, seed: int
) -> None:
    """The summary's fields from a run on the robot, and its trajectory picture (the
    camera's poses: a real run has no ground truth)."""
    from mazebot_lab.report.trajectory import plot_trajectory

    result = run.result
    summary.outcome = result.outcome
    summary.reached_target = result.outcome == "reached_target"
    summary.sim_time_s = round(result.duration_s, 6)
    summary.final_cell = None if result.final_cell is None else list(result.final_cell)
    summary.replans = result.replans
    summary.frames = result.frames
    summary.reason = result.detail or None
    summary.border_detections = result.border_detections
    summary.plan_requests = result.plan_requests
    robot = result.robot
    summary.extra["serial"] = {
        "final_cell_from": "camera",
        "robot": None if robot is None else to_payload(robot),
        "camera_readings": result.camera_readings,
        "telemetry_skipped_ticks": result.skipped_ticks,
        "robot_resets": result.robot_resets,
    }
    summary.extra["link"] = result.link
    if run.standin is not None:
        summary.extra["standin"] = run.standin
    plot_trajectory(
        run_dir / "trajectory.png",
        maze,
        result.plans,
        result.trajectory,
        title=f"{maze.name}, seed {seed} (camera)",
        start=task.start,
        target=task.target,
        ended=f"ended: {result.outcome}" + (f" ({result.detail})" if result.detail else ""),
        trajectory_label="camera's poses",
    )
