"""The closed loop in simulation: simulator, onboard controller, link and host, tick by tick."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from mazebot_lab.camera.sim_camera import image_camera
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import controller_params
from mazebot_lab.firmware.select import build_controller
from mazebot_lab.geometry import Cell, Pose, nearest_cell
from mazebot_lab.host.plan_server import PlanRecord, PlanServer
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task
from mazebot_lab.link.channel import LinkChannel
from mazebot_lab.link.messages import (
    HostMessage,
    PlanFinished,
    PlanRequest,
    RobotMessage,
    Stopped,
    to_payload,
)
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.topics import CAMERA_POSE
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import SensorFrame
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
    link_lost: int = 0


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
    to_robot: LinkChannel[HostMessage] = LinkChannel(link.latency_s, link.loss_rate, rng)
    to_host: LinkChannel[RobotMessage] = LinkChannel(link.latency_s, link.loss_rate, rng)
    server = PlanServer(
        planner,
        task.target,
        list(cfg.task.target_changes),
        cell_tolerance_m=cfg.sensors.camera.cell_tolerance_m,
    )
    result = DriveResult("timeout", 0.0, task.start, 0, 0, 0)

    def send_to_robot(message: HostMessage | None, t_s: float) -> None:
        if message is None:
            return
        if not to_robot.send(message, t_s) and recorder is not None:
            recorder.write_event(_ns(t_s), "link_lost", f"host_to_robot {message.kind}")

    # The host sees the robot with the camera, plans, and sends the first plan.
    frames = image_camera(maze, cfg, rng)  # sensors.camera.mode=image: poses from frames
    first_camera = sim.camera()
    if first_camera is not None and frames is not None:
        t_frame_s = first_camera.t_s
        first_camera = frames.see(t_frame_s, sim.truth())
        if recorder is not None:
            frames.log_frame(t_frame_s, recorder)  # sensors.camera.image_log_hz
    camera = first_camera.pose if first_camera is not None else sim.truth()
    send_to_robot(server.first_plan(task.start, task.heading), 0.0)
    if recorder is not None:
        recorder.write_maze(maze)
        recorder.write_robot_model(
            (cfg.robot.body_length_m, cfg.robot.body_width_m, cfg.robot.body_height_m)
        )
        recorder.write_event(0, "plan", f"initial plan {server.current.route.cells}")

    max_ticks = int(cfg.backend.max_sim_time_s * cfg.controller.loop_rate_hz)
    wall_next = time.perf_counter() + PROGRESS_EVERY_S
    progress = RunProgress(cfg.backend.max_sim_time_s)
    n_collisions = 0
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
        # exactly the controller's inputs and outputs, so a replay can feed them back.
        inbox = to_robot.deliver(t_s)
        if recorder is not None:
            for received in inbox:
                recorder.write_link(t_ns, "host_to_robot", received.kind, to_payload(received))
        out = controller.step(frame, inbox)
        result.frames += 1
        result.trajectory.append(truth)
        if recorder is not None:
            recorder.write_frame(t_ns, frame, (out.enc_left_since_reset, out.enc_right_since_reset))
            recorder.write_control_state(
                t_ns,
                out.operation,
                out.action_index,
                -1 if out.action_code is None else out.action_code,
                out.decision,
                out.command,
            )
            recorder.write_pose(t_ns, truth, true_cell)
        for event in out.events:
            if event.type == "border_detected":
                result.borders.append(truth)
                result.border_times_s.append(t_s)
            if recorder is not None:
                recorder.write_event(t_ns, event.type, event.detail)
        for message in out.outbox:
            if isinstance(message, PlanRequest):
                result.plan_requests.append(truth)
            if recorder is not None:
                recorder.write_link(t_ns, "robot_to_host", message.kind, to_payload(message))
            if not to_host.send(message, t_s) and recorder is not None:
                recorder.write_event(t_ns, "link_lost", f"robot_to_host {message.kind}")

        for message in to_host.deliver(t_s):
            if isinstance(message, PlanRequest):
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
        frame = sim.step_control(out.command)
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
    result.link_lost = to_robot.lost + to_host.lost
    return result
