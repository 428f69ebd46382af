"""The closed loop in simulation: simulator, onboard controller, link and host, tick by tick."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mazebot_lab.camera.sim_camera import image_camera
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import controller_params
from mazebot_lab.firmware.select import build_controller
from mazebot_lab.geometry import Cell, Pose, nearest_cell
from mazebot_lab.host.plan_server import PlanRecord, PlanServer
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task
from mazebot_lab.link.channel import ByteChannel
from mazebot_lab.link.host_link import HostLink
from mazebot_lab.link.messages import (
    LINK_EVENTS,
    LINK_KINDS,
    PROTOCOL_VERSION,
    HelloReply,
    HostMessage,
    PlanFinished,
    PlanRequest,
    RobotEvent,
    Stopped,
)
from mazebot_lab.link.robot_link import FIRMWARE_VERSION, RobotLink
from mazebot_lab.link.settings import describe, host_timing, robot_link_params, tx_budget
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import CAMERA_POSE
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import STOP, ControlFrame, SensorFrame
from mazebot_lab.robot.supervisor import TickOutput
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.run_progress import PROGRESS_LOGGER, RunProgress
from mazebot_lab.sim.simulator import Simulator

progress_log = logging.getLogger(PROGRESS_LOGGER)  # on stderr; the result line on stdout
PROGRESS_EVERY_S = 5.0  # wall-clock seconds between progress lines on long runs


@dataclass
class DriveResult:
    outcome: str
    sim_time_s: float
    final_cell: Cell
    frames: int
    replans: int
    collisions: int
    detail: str = ""
    trajectory: list[Pose] = field(default_factory=list)
    borders: list[Pose] = field(default_factory=list)  # true pose at each detected border
    border_times_s: list[float] = field(default_factory=list)  # and when it was detected
    plan_requests: list[Pose] = field(default_factory=list)  # true pose at each plan request
    collision_points: list[tuple[float, float]] = field(default_factory=list)
    plans: list[list[Cell]] = field(default_factory=list)
    link_lost: int = 0  # frames the simulated link lost, both ways
    link: dict[str, Any] = field(default_factory=dict)  # the link's counters (summary.json)


@dataclass(frozen=True)
class TickView:
    """One control tick as a watcher (the lab console) sees it: true pose, readings, plan."""

    t_s: float
    pose: Pose
    cell: Cell
    frame: SensorFrame
    output: TickOutput
    plan: PlanRecord
    target: Cell
    collisions: int


# Called once per control tick; returns a target the user picked meanwhile, or None.
Observer = Callable[[TickView], Cell | None]


def _ns(t_s: float) -> int:
    return round(t_s * 1e9)


def drive_sim(
    maze: Maze,
    cfg: RunConfig,
    task: Task,
    planner: RoutePlanner,
    tables: ControlTables,
    rng: np.random.Generator,
    recorder: Recorder | None,
    observer: Observer | None = None,
) -> DriveResult:
    """Run until the target is reached, or stop, timeout, collision, front stop or lost."""
    sim = Simulator(maze, cfg, rng)
    frame = sim.reset(task.start, task.heading)
    params = controller_params(tables, cfg.localization, cfg.robot)
    controller = build_controller(params, cfg.controller.implementation)
    link = cfg.backend.link
    # The link carries the protocol's bytes at the baud rate (docs/link_protocol.md): the host
    # end is HostLink, the robot end the implementation's own (Python, or the C mb_link_t).
    to_robot = ByteChannel(
        cfg.backend.baudrate, link.latency_s, link.loss_rate, link.corruption_rate, rng
    )
    to_host = ByteChannel(
        cfg.backend.baudrate, link.latency_s, link.loss_rate, link.corruption_rate, rng
    )
    host = HostLink(host_timing(cfg))
    robot_params = robot_link_params(cfg, params)
    robot_link = _robot_end(robot_params, cfg.controller.implementation)
    server = PlanServer(
        planner,
        task.target,
        list(cfg.task.target_changes),
        cell_tolerance_m=cfg.sensors.camera.cell_tolerance_m,
    )
    result = DriveResult("timeout", 0.0, task.start, 0, 0, 0)

    def send_to_robot(message: HostMessage | None, t_s: float) -> None:
        if message is not None:
            host.send(message, t_s)

    # The host sees the robot with the camera, plans, and sends the first plan.
    frames = image_camera(maze, cfg, rng)  # sensors.camera.mode=image: poses from frames
    first_camera = sim.camera()
    if first_camera is not None and frames is not None:
        t_frame_s = first_camera.t_s
        first_camera = frames.see(t_frame_s, sim.truth())
        if recorder is not None:
            frames.log_frame(t_frame_s, recorder)  # sensors.camera.image_log_hz
    camera = first_camera.pose if first_camera is not None else sim.truth()
    host.connect(0.0)
    send_to_robot(server.first_plan(task.start, task.heading), 0.0)
    if recorder is not None:
        recorder.write_event(0, "link_config", describe(cfg))
        recorder.write_maze(maze)
        recorder.write_robot_model(
            (cfg.robot.body_length_m, cfg.robot.body_width_m, cfg.robot.body_height_m)
        )
        recorder.write_event(0, "plan", f"initial plan {server.current.route.cells}")

    max_ticks = int(cfg.backend.max_sim_time_s * cfg.controller.loop_rate_hz)
    wall_next = time.perf_counter() + PROGRESS_EVERY_S
    progress = RunProgress(cfg.backend.max_sim_time_s)
    n_collisions = 0
    n_failures = 0
    was_silent = False
    outcome: str | None = None
    for _tick in range(max_ticks):
        t_s = frame.t_s
        t_ns = _ns(t_s)
        truth = sim.truth()
        true_cell = nearest_cell(truth.x_m, truth.y_m)
        seen = sim.camera()
        if seen is not None and frames is not None:
            t_frame_s = seen.t_s
            seen = frames.see(t_frame_s, truth)
            if recorder is not None:
                frames.log_frame(t_frame_s, recorder)
        if seen is not None:
            camera = seen.pose
            if recorder is not None:
                recorder.write_pose(_ns(seen.t_s), seen.pose, seen.cell, CAMERA_POSE, False)
        server.update_target(t_s, true_cell)

        # /link holds what the robot received at the tick it received it, and what it sent:
        # exactly the controller's inputs and outputs, so a replay can feed them back; and
        # the link's own frames (LINK_KINDS) as the host wrote and read them.
        now_ms = round(t_s * 1000)
        robot_link.receive(to_robot.deliver(t_s), now_ms)
        inbox = robot_link.take()
        if recorder is not None:
            for received in inbox:
                recorder.write_link_message(t_ns, "host_to_robot", received)
        out = controller.step(frame, inbox)
        held = robot_link.hold(now_ms)  # a host stop or the watchdog stands the motors
        up = robot_link.transmit(out, ControlFrame.of(frame), now_ms, to_host.backlog(t_s))
        to_host.send(up, t_s)
        _log_lost(recorder, t_ns, "robot_to_host", to_host)
        result.frames += 1
        result.trajectory.append(truth)
        if recorder is not None:
            recorder.write_tick(
                t_ns,
                frame,
                (out.enc_left_since_reset, out.enc_right_since_reset),
                out.operation,
                out.action_index,
                -1 if out.action_code is None else out.action_code,
                out.decision,
                out.command,
                truth,
                true_cell,
            )
        for event in out.events:
            if event.type == "border_detected":
                result.borders.append(truth)
                result.border_times_s.append(t_s)
            if recorder is not None:
                recorder.write_event(t_ns, event.type, event.detail)
        for sent_message in out.outbox:
            if isinstance(sent_message, PlanRequest):
                result.plan_requests.append(truth)
            if recorder is not None:
                recorder.write_link_message(t_ns, "robot_to_host", sent_message)

        for message in host.feed(to_host.deliver(t_s), t_s):
            if message.kind in LINK_KINDS and recorder is not None:
                recorder.write_link_message(t_ns, "robot_to_host", message)
            if isinstance(message, HelloReply):
                mismatch = _handshake_mismatch(message, robot_params.tables_hash)
                if mismatch and recorder is not None:
                    recorder.write_event(t_ns, "handshake_mismatch", mismatch)
            elif isinstance(message, RobotEvent) and message.code in LINK_EVENTS:
                if recorder is not None:
                    detail = ", ".join(str(a) for a in message.args)
                    recorder.write_event(t_ns, LINK_EVENTS[message.code], detail)
            elif isinstance(message, PlanRequest):
                before = server.replans
                send_to_robot(server.answer(message, camera), t_s)
                if server.replans > before and recorder is not None:
                    recorder.write_event(t_ns, "replan", server.current.reason)
            elif isinstance(message, Stopped):
                outcome, result.detail = "front_stop", "a front sensor read below the threshold"
            elif isinstance(message, PlanFinished):
                if true_cell == server.target and message.reason == "stop":
                    outcome = "reached_target"
                    if recorder is not None:
                        recorder.write_event(t_ns, "target_reached", str(list(true_cell)))
                elif server.replans >= cfg.task.max_replans:
                    outcome = "lost"
                    result.detail = f"stopped in {list(true_cell)} after {server.replans} replans"
                else:
                    plan = server.restart(camera, f"stopped in {list(true_cell)}, not at target")
                    if recorder is not None:
                        recorder.write_event(t_ns, "replan", server.current.reason)
                    send_to_robot(plan, t_s)
            if server.failure is not None and outcome is None:
                outcome, result.detail = "lost", server.failure
        if outcome is None and server.replans > cfg.task.max_replans:
            outcome = "lost"
            result.detail = f"{server.replans} replans: the host cannot mend the disagreement"
        silent = host.silent(t_s)
        if silent and not was_silent and recorder is not None:
            recorder.write_event(t_ns, "link_silent", f"{host.silence_s(t_s):.2f} s")
        was_silent = silent
        while len(host.failures) > n_failures:
            if recorder is not None:
                recorder.write_event(t_ns, "link_failure", host.failures[n_failures])
            n_failures += 1
        to_robot.send(host.poll(t_s), t_s)
        _log_lost(recorder, t_ns, "host_to_robot", to_robot)
        if recorder is not None:
            for sent in host.drain_sent():
                if sent.message.kind in LINK_KINDS:
                    recorder.write_link_message(t_ns, "host_to_robot", sent.message, sent.seq)
        else:
            host.drain_sent()

        if len(sim.collisions) > n_collisions:
            for hit in sim.collisions[n_collisions:]:
                result.collision_points.append((hit.x_m, hit.y_m))
                if recorder is not None:
                    where = f"{hit.hit} at ({hit.x_m:.3f}, {hit.y_m:.3f}) m"
                    recorder.write_event(_ns(hit.t_s), "collision", where)
            n_collisions = len(sim.collisions)
            if outcome is None:
                first = sim.collisions[0]
                outcome = "collision"
                result.detail = f"hit a {first.hit} at ({first.x_m:.3f}, {first.y_m:.3f}) m"
        if observer is not None:
            view = TickView(
                t_s, truth, true_cell, frame, out, server.current, server.target, n_collisions
            )
            picked = observer(view)
            if picked is not None and picked != server.target:
                server.change_target(picked)
                if recorder is not None:
                    recorder.write_event(t_ns, "target_changed", str(list(picked)))
        if outcome is not None:
            break
        frame = sim.step_control(STOP if held else out.command)
        progress.advance(t_s)
        if time.perf_counter() > wall_next:
            wall_next += PROGRESS_EVERY_S
            progress_log.info("  ... sim %6.1f s, cell %s, %s", t_s, list(true_cell), out.operation)

    progress.close()
    truth = sim.truth()
    result.outcome = outcome or "timeout"
    result.sim_time_s = sim.t_s
    result.final_cell = nearest_cell(truth.x_m, truth.y_m)
    result.replans = server.replans
    result.collisions = len(sim.collisions)
    result.plans = [p.route.cells for p in server.plans]
    result.link_lost = to_robot.frames_lost + to_host.frames_lost
    result.link = _link_counters(cfg, host, robot_link, to_robot, to_host)
    if recorder is not None:
        robot = result.link["robot"]
        recorder.write_event(
            _ns(sim.t_s),
            "link_stats",
            f"telemetry {robot.get('telemetry_sent', 0)} sent, "
            f"{robot.get('telemetry_deferred', 0)} deferred by the bandwidth; "
            f"{to_host.bytes_sent} bytes up, {to_robot.bytes_sent} down; "
            f"{result.link_lost} frames lost",
        )
    return result


RobotEnd = RobotLink | Any  # the C one (mazebot_lab.firmware.link.CoreRobotLink) alike


def _robot_end(params: Any, implementation: str) -> RobotEnd:
    if implementation == "firmware":
        from mazebot_lab.firmware.link import CoreRobotLink

        return CoreRobotLink(params)
    return RobotLink(params)


def _log_lost(recorder: Recorder | None, t_ns: int, direction: str, link: ByteChannel) -> None:
    for size in link.drain_lost():
        if recorder is not None:
            recorder.write_event(t_ns, "link_lost", f"{direction}: a frame of {size} bytes")


def _handshake_mismatch(reply: HelloReply, tables_hash: int) -> str:
    """What in the robot's handshake reply differs from the host's config ("" if nothing)."""
    problems = []
    if reply.protocol != PROTOCOL_VERSION:
        problems.append(f"protocol {reply.protocol}, the host speaks {PROTOCOL_VERSION}")
    if (reply.firmware_major, reply.firmware_minor) != FIRMWARE_VERSION:
        problems.append(
            f"firmware {reply.firmware_major}.{reply.firmware_minor}, the host expects "
            f"{FIRMWARE_VERSION[0]}.{FIRMWARE_VERSION[1]}"
        )
    if reply.tables_hash != tables_hash:
        problems.append(f"tables hash {reply.tables_hash:08x}, the config's is {tables_hash:08x}")
    return "; ".join(problems)


def _link_counters(
    cfg: RunConfig,
    host: HostLink,
    robot: RobotEnd,
    to_robot: ByteChannel,
    to_host: ByteChannel,
) -> dict[str, Any]:
    def channel(c: ByteChannel) -> dict[str, int]:
        return {
            "bytes": c.bytes_sent,
            "frames_lost": c.frames_lost,
            "bytes_corrupted": c.bytes_corrupted,
        }

    return {
        "baudrate": cfg.backend.baudrate,
        "tx_budget": tx_budget(cfg),
        "telemetry_every": cfg.backend.link.telemetry_every,
        "host_to_robot": channel(to_robot),
        "robot_to_host": channel(to_host),
        "host": dict(sorted(host.counters.items())),
        "host_dropped": dict(sorted(host.decoder.dropped.items())),
        "robot": dict(sorted(robot.counters.items())),
        "robot_dropped": dict(sorted(robot.dropped.items())),
    }
