"""The robot stand-in: a simulated robot on the far end of a local ``socket://`` port.

It is what the robot is, made of the project's own parts: the simulated world (pymunk body,
sensors, motors), the onboard controller (Python or the firmware's core) and the robot's end
of the link (``RobotLink``, the firmware's ``mb_link`` in Python), in a thread of its own.
It ticks at the controller's 20 Hz on its own clock (``speed`` times real time), carries at
most the HC-05's 9600 baud each way, and can be made to misbehave: corrupt bytes, drop
frames, hang up, restart (power-cycle its controller and link), or stop reading and
writing. ``backend.standin=true`` drives a run against it through the serial backend.
"""

from __future__ import annotations

import dataclasses
import socket
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from mazebot_lab.camera.sim_camera import image_camera
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import controller_params
from mazebot_lab.firmware.select import Controller, build_controller
from mazebot_lab.geometry import Pose
from mazebot_lab.host.pose_source import (
    PoseBoard,
    PoseSource,
    RenderedPoseSource,
    SimulatedPoseSource,
)
from mazebot_lab.host.task import Task
from mazebot_lab.link.robot_link import RobotLink, RobotLinkParams
from mazebot_lab.link.settings import robot_link_params
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import STOP, ControlFrame, MotorCommand
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.sim.simulator import Simulator

FRAME_END = 0x00  # frames on the wire end with a zero byte (COBS)
ACCEPT_POLL_S = 0.05


@dataclass
class LinkFaults:
    """What the stand-in does to the bytes, both ways (drawn from its own generator)."""

    corrupt_rate: float = 0.0  # each byte flipped with this probability
    drop_rate: float = 0.0  # each whole frame lost with this probability

    def __post_init__(self) -> None:
        for name in ("corrupt_rate", "drop_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"stand-in {name} {getattr(self, name)} is not in [0, 1]")


@dataclass
class _Mangler:
    """Applies LinkFaults to one direction's byte stream, frame by frame."""

    faults: LinkFaults
    rng: np.random.Generator
    partial: bytearray = field(default_factory=bytearray)
    corrupted: int = 0
    dropped: int = 0

    def __call__(self, data: bytes) -> bytes:
        if not (self.faults.corrupt_rate or self.faults.drop_rate):
            return data
        out = bytearray()
        for byte in data:
            self.partial.append(byte)
            if byte == FRAME_END:
                out += self._frame(bytes(self.partial))
                self.partial.clear()
        return bytes(out)

    def _frame(self, frame: bytes) -> bytes:
        if self.faults.drop_rate and self.rng.random() < self.faults.drop_rate:
            self.dropped += 1
            return b""
        if not self.faults.corrupt_rate:
            return frame
        flips = self.rng.random(len(frame)) < self.faults.corrupt_rate
        if not flips.any():
            return frame
        self.corrupted += int(flips.sum())
        buf = np.frombuffer(frame, dtype=np.uint8).copy()
        buf[flips] ^= self.rng.integers(1, 256, int(flips.sum()), dtype=np.uint8)
        return buf.tobytes()


class RobotStandIn:
    """A simulated robot serving one connection on ``url``; start() it, then stop() it."""

    def __init__(
        self,
        maze: Maze,
        cfg: RunConfig,
        task: Task,
        tables: ControlTables,
        tables_hash: int,
        rng: np.random.Generator,
        speed: float = 1.0,
        faults: LinkFaults | None = None,
    ) -> None:
        if not speed > 0:
            raise ValueError(f"backend.standin_speed={speed} must be > 0")
        self.cfg = cfg
        self.speed = speed
        self.period_s = 1.0 / cfg.controller.loop_rate_hz
        self.period_ms = round(1000 * self.period_s)
        self._params: ControllerParams = controller_params(tables, cfg.localization, cfg.robot)
        # the robot end's settings of this config (backend.link.*), with the given hash (a
        # robot flashed from another config)
        self._link_params: RobotLinkParams = dataclasses.replace(
            robot_link_params(cfg, self._params), tables_hash=tables_hash
        )
        # 10 bits a byte on the UART: what one control period carries each way
        self.budget = max(1, int(cfg.backend.baudrate / 10 * self.period_s))
        world_rng, self._fault_rng = rng.spawn(2)
        self.sim = Simulator(maze, cfg, world_rng)
        self._frame = self.sim.reset(task.start, task.heading)
        self.board = PoseBoard(self.sim.truth())
        self.controller: Controller = build_controller(self._params, cfg.controller.implementation)
        self.robot_link = RobotLink(self._link_params)
        faults = faults or LinkFaults()
        self._to_robot = _Mangler(faults, self._fault_rng)
        self._to_host = _Mangler(faults, self._fault_rng)
        self._server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._server.bind(("127.0.0.1", 0))
        self._server.listen(1)
        self.url = f"socket://127.0.0.1:{self._server.getsockname()[1]}"
        self._thread = threading.Thread(target=self._serve, name="robot-stand-in", daemon=True)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._reset_requested = False
        self._hangup_requested = False
        self.deaf = False  # stops reading (the robot hears nothing)
        self.mute = False  # stops writing (the host hears nothing)
        # what happened, for tests and the run's report
        self.ticks = 0
        self.resets = 0
        self.connected = False
        self.hung_up = False
        self.error: str | None = None
        self.last_command: MotorCommand = STOP
        self.last_operation = "idle"  # the controller's operation at the last tick
        self.held_ticks = 0  # ticks the robot's link held the motors (stop or watchdog)
        self.truth_log: list[Pose] = []

    # ------------------------------------------------------------------ control

    def start(self) -> RobotStandIn:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)
        self._server.close()

    def __enter__(self) -> RobotStandIn:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def pose_source(self, rng: np.random.Generator) -> PoseSource:
        """The simulated overhead camera watching this stand-in's world (its rendered
        frames with ``sensors.camera.mode=image``)."""
        camera = self.cfg.sensors.camera
        frames = image_camera(self.sim.maze, self.cfg, rng)
        if frames is None:
            return SimulatedPoseSource(self.board.read, camera, rng)
        return RenderedPoseSource(self.board.read, frames.see, 1.0 / camera.rate_hz / self.speed)

    def reset_robot(self) -> None:
        """Power-cycle the robot at its next tick: a fresh controller and link; the body
        stays where it is."""
        with self._lock:
            self._reset_requested = True

    def hang_up(self) -> None:
        """Close the connection at the next tick (the Bluetooth link drops)."""
        with self._lock:
            self._hangup_requested = True

    @property
    def t_s(self) -> float:
        return self.ticks * self.period_s

    @property
    def moving(self) -> bool:
        c = self.last_command
        return c.duty_left > 0 or c.duty_right > 0

    @property
    def mangled(self) -> dict[str, int]:
        return {
            "corrupted_bytes_to_robot": self._to_robot.corrupted,
            "dropped_frames_to_robot": self._to_robot.dropped,
            "corrupted_bytes_to_host": self._to_host.corrupted,
            "dropped_frames_to_host": self._to_host.dropped,
        }

    # ------------------------------------------------------------------ the thread

    def _serve(self) -> None:
        try:
            conn = self._accept()
            if conn is None:
                return
            self.connected = True
            try:
                self._run(conn)
            finally:
                conn.close()
        except Exception as exc:
            self.error = f"{type(exc).__name__}: {exc}"

    def _accept(self) -> socket.socket | None:
        self._server.settimeout(ACCEPT_POLL_S)
        while not self._stop.is_set():
            try:
                conn, _ = self._server.accept()
            except TimeoutError:
                continue
            conn.setblocking(False)
            return conn
        return None

    def _run(self, conn: socket.socket | None) -> None:
        rx = bytearray()  # arrived, not yet through the UART
        tx = bytearray()  # written by the firmware, not yet through the UART
        wall0 = time.monotonic()
        while not self._stop.is_set():
            with self._lock:
                reset, self._reset_requested = self._reset_requested, False
                hangup, self._hangup_requested = self._hangup_requested, False
            if reset:
                self.resets += 1
                self.controller = build_controller(self._params, self.cfg.controller.implementation)
                self.robot_link = RobotLink(self._link_params)
                rx.clear()
                tx.clear()
            if hangup and conn is not None:
                conn.close()
                conn = None
                self.hung_up = True
            if conn is not None:
                conn = self._read(conn, rx)
            now_ms = self.ticks * self.period_ms
            take = bytes(rx[: self.budget])
            del rx[: self.budget]
            if not self.deaf:
                self.robot_link.receive(take, now_ms)
            inbox = self.robot_link.take()
            hold = self.robot_link.hold(now_ms)
            out = self.controller.step(self._frame, inbox)
            command = STOP if hold else out.command
            self.held_ticks += hold
            data = self.robot_link.transmit(out, ControlFrame.of(self._frame), now_ms, len(tx))
            if not self.mute:
                tx += data
            send = self._to_host(bytes(tx[: self.budget]))
            del tx[: self.budget]
            if conn is not None and send:
                conn = self._write(conn, send)
            self.last_command = command
            self.last_operation = out.operation
            self._frame = self.sim.step_control(command)
            self.ticks += 1
            truth = self.sim.truth()
            self.truth_log.append(truth)
            self.board.publish(truth)
            due = wall0 + self.ticks * self.period_s / self.speed
            pause = due - time.monotonic()
            if pause > 0:
                self._stop.wait(pause)

    def _read(self, conn: socket.socket, rx: bytearray) -> socket.socket | None:
        try:
            data = conn.recv(4096)
        except BlockingIOError:
            return conn
        except OSError:
            data = b""
        if not data:  # the host hung up
            conn.close()
            self.hung_up = True
            return None
        rx += self._to_robot(data)
        return conn

    def _write(self, conn: socket.socket, data: bytes) -> socket.socket | None:
        try:
            conn.sendall(data)
        except OSError:
            conn.close()
            self.hung_up = True
            return None
        return conn
