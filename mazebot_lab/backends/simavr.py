"""The simavr backend: the robot's firmware (.elf) on an emulated ATmega328P, its pins driven by
the simulated world in lock step, the host on the other end of its UART.

Lock step (``LockStep``): one physics step of the pymunk world (``backend.physics_rate_hz``,
200 Hz: 80 000 AVR cycles at 16 MHz) per slice of emulated cycles. Before a slice, the motor
pins (timer 1's duty on 9 and 10, direction on 12 and 13) set the motor model's command for
the step and the wheels' rim speeds over it; the harness turns each wheel's travel into
encoder pin edges at the cycle they fall (the sim backend's disc: the same phase at power-on,
the same segments). While the slice runs, the firmware's QTR-RC read asks the reflectance
model for the four td values at its start (each line falls td after the firmware releases it)
and its magnetometer read asks the magnetometer model for the field (the HMC5883L's data
registers, in counts at the gain the firmware set). Both see the body's pose at the start of
the slice (at most one physics step, 5 ms, old). Then the body takes its step.

Each control tick is seen through a probe at the entry of the firmware's ``motors_apply``
(the tick's end): the frame the firmware read and its tick output are read from its RAM. The
backend records ``/truth/pose`` at each tick and matches the firmware's border detections and
plan requests against the true trajectory, as a simulated run does.

The host is the serial backend's session (``SerialSession``), stepped in simulated time at
each physics step: handshake, plan, plan requests answered from the simulated camera's pose,
telemetry recorded on ``/control/state``, ``/sensors/*`` and ``/events``, the outcome. Its
bytes reach the firmware only through the UART, over the sim backend's wire model
(``SimLink``: ``backend.link``'s latency, loss and corruption at ``backend.baudrate``), in
process (``backend.uart=queue``) or through a pseudo-terminal (``backend.uart=pty``). The same
config and seed give the same log: the emulation is cycle-exact and every random draw comes
from the run's generator in the order the firmware asks.
"""

from __future__ import annotations

import ctypes
import logging
import os
import select
import subprocess
import time
import tty
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mazebot_lab.backends.serial import STOP_GRACE_S, expected_identity, new_session
from mazebot_lab.backends.serial_port import PortClosed
from mazebot_lab.backends.sim import DriveResult, Observer
from mazebot_lab.backends.simavr_harness import F_CPU_HZ, Harness, build_firmware
from mazebot_lab.config.schema import CameraConfig, RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.firmware.controller import tick_output
from mazebot_lab.firmware.structs import (
    COMMAND_FIELDS,
    EVENT_FIELDS,
    FRAME_FIELDS,
    message_fields,
    output_fields,
)
from mazebot_lab.geometry import Pose, nearest_cell
from mazebot_lab.host.pose_source import SimulatedPoseSource
from mazebot_lab.host.route import RoutePlanner
from mazebot_lab.host.task import Task
from mazebot_lab.link.channel import ByteChannel
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import MotorCommand, SensorFrame
from mazebot_lab.robot.supervisor import TickOutput
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.run_progress import PROGRESS_LOGGER, RunProgress
from mazebot_lab.sim.camera import CameraReading
from mazebot_lab.sim.motors import MotorState, motor_steps
from mazebot_lab.sim.simulator import Simulator

progress_log = logging.getLogger(PROGRESS_LOGGER)
PROGRESS_EVERY_S = 5.0

# The firmware's symbols (mazebot.ino's statics, C++ names): the tick's end and what it read
# and decided.
TICK_END_SYMBOL = "_Z12motors_applyPK12mb_command_tPK10encoders_t"
FRAME_SYMBOL = "_ZL5frame"
OUTPUT_SYMBOL = "_ZL3out"
# The firmware's bytes reach the wire model already paced by its UART: the wire only delays.
UART_PACED_BAUD = 10_000_000


# The core's structs as avr-gcc lays them out: the host library's fields (firmware/structs.py),
# packed, with 16-bit pointers.
class AvrFrame(ctypes.LittleEndianStructure):
    _pack_ = 1
    _fields_ = FRAME_FIELDS


class AvrCommand(ctypes.LittleEndianStructure):
    _pack_ = 1
    _fields_ = COMMAND_FIELDS


class AvrEvent(ctypes.LittleEndianStructure):
    _pack_ = 1
    _fields_ = EVENT_FIELDS


class AvrMessage(ctypes.LittleEndianStructure):
    _pack_ = 1
    _fields_ = message_fields(ctypes.c_uint16)


class AvrOutput(ctypes.LittleEndianStructure):
    _pack_ = 1
    _fields_ = output_fields(AvrCommand, AvrEvent, AvrMessage)


def check_layout(elf: Path) -> None:
    """The firmware's frame and tick output are the sizes the mirrors above expect (avr-nm)."""
    listing = subprocess.run(
        ["avr-nm", "-S", str(elf)], capture_output=True, text=True, check=False
    ).stdout
    sizes = {}
    for line in listing.splitlines():
        fields = line.split()
        if len(fields) == 4:
            sizes[fields[3]] = int(fields[1], 16)
    for symbol, mirror in ((FRAME_SYMBOL, AvrFrame), (OUTPUT_SYMBOL, AvrOutput)):
        if sizes.get(symbol) != ctypes.sizeof(mirror):
            raise RuntimeError(
                f"the firmware's {symbol} is {sizes.get(symbol)} bytes, backend=simavr reads "
                f"{ctypes.sizeof(mirror)}: mb_types.h changed (update backends/simavr.py)"
            )


def check_config(cfg: RunConfig) -> None:
    """What backend=simavr cannot run, as one clear error before anything is built."""
    if cfg.sensors.reflectance.mode != "on":
        raise ConfigError(
            f"backend=simavr drives the QTR lines with emitters-on readings only: "
            f"sensors.reflectance.mode={cfg.sensors.reflectance.mode} is not supported"
        )
    cycles = F_CPU_HZ / cfg.backend.physics_rate_hz
    if cycles != int(cycles) or cycles < 1:
        raise ConfigError(
            f"backend.physics_rate_hz {cfg.backend.physics_rate_hz} must divide the AVR's "
            f"{F_CPU_HZ} Hz clock"
        )


class LockStep:
    """The simulated world and the emulated robot, advanced together one physics step at a time."""

    def __init__(
        self,
        maze: Maze,
        cfg: RunConfig,
        rng: np.random.Generator,
        harness: Harness,
        task: Task,
    ) -> None:
        check_config(cfg)
        cycles = F_CPU_HZ / cfg.backend.physics_rate_hz
        self.cfg = cfg
        self.rng = rng
        self.harness = harness
        self.cycles_per_step = int(cycles)
        self.dt_s = 1.0 / cfg.backend.physics_rate_hz
        self.sim = Simulator(maze, cfg, rng)
        self.sim.reset(task.start, task.heading)  # the body, the models, the discs' phases
        # The firmware counts rising edges of a disc with two divisions per count
        # (encoders.h: 38 divisions, 19 counts a turn); the sim backend counts every change
        # of a disc with one division per count. Both count encoder_counts_per_rev a turn.
        left_m, right_m = self.sim._travel_m  # the discs' power-on phase
        harness.set_encoders(2.0 * self.sim.segments_per_m, left_m, right_m)
        harness.set_baud(cfg.backend.baudrate)
        self.motor = MotorState()
        self.steps = 0
        self.share = 1.0 - cfg.sensors.encoders.slip
        harness.on_qtr(self._qtr)
        harness.on_mag(self._mag)
        harness.on_probe(self._probe)
        harness.add_probe(harness.symbol(TICK_END_SYMBOL))
        self._frame_at = harness.symbol(FRAME_SYMBOL)
        self._output_at = harness.symbol(OUTPUT_SYMBOL)
        self.ticks: list[tuple[SensorFrame, TickOutput]] = []
        self.command = MotorCommand(0, 0, 1, 1)

    @property
    def t_s(self) -> float:
        return self.steps * self.dt_s

    def _qtr(self, cycle: int, emitters_on: bool) -> tuple[float, float, float, float]:
        sim = self.sim
        reading = sim.reflectance.read(sim.body.space, sim.body.pose(), cycle / F_CPU_HZ, self.rng)
        # A reading at the timeout saw no light: that line does not fall within the read.
        timeout = self.cfg.sensors.reflectance.timeout_us
        a, b, c, d = (10.0 * timeout if td >= timeout else td for td in reading.td_us)
        return (a, b, c, d)

    def _mag(self, _cycle: int) -> tuple[float, float, float]:
        return self.sim.magnetometer.read(self.sim.body.pose(), self.rng)

    def _probe(self, cycle: int, _probe: int) -> None:
        frame = AvrFrame.from_buffer_copy(
            self.harness.read_ram(self._frame_at, ctypes.sizeof(AvrFrame))
        )
        out = AvrOutput.from_buffer_copy(
            self.harness.read_ram(self._output_at, ctypes.sizeof(AvrOutput))
        )
        td = frame.td_us
        mag = frame.mag_uT
        sensed = SensorFrame(
            t_s=cycle / F_CPU_HZ,
            td_us=(td[0], td[1], td[2], td[3]),
            mag_uT=(float(mag[0]), float(mag[1]), float(mag[2])),
            enc_left=frame.enc_left,
            enc_right=frame.enc_right,
        )
        self.ticks.append((sensed, tick_output(out)))

    def step(self) -> None:
        """One physics step: the motor pins drive the wheels, the AVR runs its cycles."""
        duty_l, duty_r, dir_l, dir_r = self.harness.motors()
        self.command = MotorCommand(duty_l, duty_r, dir_l, dir_r)
        (left,), (right,) = motor_steps(
            self.motor, self.command, self.dt_s, 1, self.cfg.robot.motors
        )
        self.harness.set_wheel_speeds(left, right)
        self.harness.run((self.steps + 1) * self.cycles_per_step)
        body = self.sim.body
        body.t_s = self.t_s
        body.drive([left * self.share], [right * self.share], self.dt_s)
        self.motor = MotorState(left, right)
        self.steps += 1

    def take_ticks(self) -> list[tuple[SensorFrame, TickOutput]]:
        ticks, self.ticks = self.ticks, []
        return ticks


class SimLink:
    """The wire between the firmware's UART and the host: ``backend.link``'s latency, frame
    loss and byte corruption (the sim backend's ``ByteChannel``, one each way) at
    ``backend.baudrate``. ``pump`` at each physics step moves what the firmware sent onto the
    wire and what has arrived for it into its UART (which takes a byte per byte-time).

    The firmware's UART already sends at the baud rate, so its bytes go on the wire a whole
    frame at a time (loss is drawn per frame) when the frame's last byte is out, and the wire
    adds only its latency; the host's frames go on the wire at the baud rate."""

    def __init__(self, harness: Harness, cfg: RunConfig, rng: np.random.Generator) -> None:
        link = cfg.backend.link
        self.harness = harness
        self.to_robot = ByteChannel(
            cfg.backend.baudrate, link.latency_s, link.loss_rate, link.corruption_rate, rng
        )
        self.to_host = ByteChannel(
            UART_PACED_BAUD, link.latency_s, link.loss_rate, link.corruption_rate, rng
        )
        self._partial = bytearray()  # the firmware's frame still on its way out
        self.t_s = 0.0

    def pump(self, t_s: float) -> None:
        self.t_s = t_s
        self._partial += self.harness.uart_read()
        end = self._partial.rfind(0)
        if end >= 0:
            self.to_host.send(bytes(self._partial[: end + 1]), t_s)
            del self._partial[: end + 1]
        arrived = self.to_robot.deliver(t_s)
        if arrived and self.harness.uart_write(arrived) < len(arrived):
            raise PortClosed("the UART's input queue is full: the firmware takes no bytes")

    def host_write(self, data: bytes) -> None:
        self.to_robot.send(data, self.t_s)

    def host_read(self) -> bytes:
        return self.to_host.deliver(self.t_s)

    def counters(self) -> dict[str, int]:
        return {
            f"{name}_{key}": getattr(channel, key)
            for name, channel in (("to_robot", self.to_robot), ("to_host", self.to_host))
            for key in ("frames_lost", "bytes_corrupted")
        }


class QueuePort:
    """The host's end of the wire in-process (the serial backend's ``Port``)."""

    def __init__(self, link: SimLink) -> None:
        self.link = link
        self.name = "simavr:uart0"
        self.path: str | None = None

    def read(self) -> bytes:
        return self.link.host_read()

    def write(self, data: bytes) -> None:
        self.link.host_write(data)

    def close(self) -> None:
        pass


class PtyPort:
    """The host's end of the wire on a pseudo-terminal: the host talks to its slave end
    (``/dev/pts/N``, a path unique to the run) through pyserial, as to the robot's port.

    Every exchange waits until its bytes are through the kernel (each side counts what it
    put in), so a run repeats exactly as in-process; ``timeout_s`` of wall time bounds a wait.
    """

    def __init__(self, link: SimLink, baudrate: int, timeout_s: float = 5.0) -> None:
        import serial  # type: ignore[import-untyped]

        self.link = link
        self.timeout_s = timeout_s
        self._master, slave = os.openpty()
        tty.setraw(slave)  # the link's bytes as they are
        self.path = os.ttyname(slave)
        self.name = self.path
        self._handle = serial.serial_for_url(self.path, baudrate=baudrate, timeout=timeout_s)
        os.close(slave)  # the host's handle keeps the slave end open
        self._to_host = 0  # bytes put into the master for the host
        self._taken = 0  # of those, read by the host

    def read(self) -> bytes:
        arrived = self.link.host_read()
        if arrived:
            os.write(self._master, arrived)
            self._to_host += len(arrived)
        need = self._to_host - self._taken
        if need <= 0:
            return b""
        data = bytes(self._handle.read(need))
        self._taken += len(data)
        if len(data) < need:
            raise PortClosed(f"the pty {self.path} passed {len(data)} of the robot's {need} bytes")
        return data

    def write(self, data: bytes) -> None:
        if not data:
            return
        self._handle.write(data)
        self._handle.flush()
        got = bytearray()
        deadline = time.monotonic() + self.timeout_s
        while len(got) < len(data):
            left = deadline - time.monotonic()
            ready, _, _ = select.select([self._master], [], [], max(left, 0.0))
            if not ready:
                raise PortClosed(f"the pty {self.path} did not pass the host's bytes on")
            got += os.read(self._master, len(data) - len(got))
        self.link.host_write(bytes(got))

    def close(self) -> None:
        if self._master < 0:
            return  # the session closes its port; the backend closes it again
        self._handle.close()
        os.close(self._master)
        self._master = -1


class ImagePoseSource(SimulatedPoseSource):
    """``sensors.camera.mode=image`` in simulated time: each camera period a frame of the
    world is rendered and the robot found in it, in the host's step (the sim backend's way;
    the serial backend's stand-in renders on the wall clock instead)."""

    def __init__(
        self,
        truth: Callable[[], Pose],
        see: Callable[[float, Pose], CameraReading | None],
        cfg: CameraConfig,
        rng: np.random.Generator,
    ) -> None:
        super().__init__(truth, cfg, rng)
        self._see = see

    def latest(self, t_s: float) -> CameraReading | None:
        if super().latest(t_s) is None:  # not due yet (a due one is replaced by the frame's)
            return None
        return self._see(t_s, self._truth())


def _ns(t_s: float) -> int:
    return round(t_s * 1e9)


def drive_simavr(
    maze: Maze,
    cfg: RunConfig,
    task: Task,
    planner: RoutePlanner,
    tables: ControlTables,
    rng: np.random.Generator,
    recorder: Recorder | None,
    observer: Observer | None = None,
) -> DriveResult:
    """Run the firmware in simavr, the serial backend's session as its host, until the
    session is over or the robot touches a wall."""
    if observer is not None:
        raise ConfigError("backend=simavr runs without a watcher (the console drives backend=sim)")
    check_config(cfg)
    library, elf = build_firmware(cfg)
    check_layout(elf)
    harness = Harness(library, elf)
    try:
        world = LockStep(maze, cfg, rng, harness, task)
        link = SimLink(harness, cfg, rng)
        port: QueuePort | PtyPort = (
            PtyPort(link, cfg.backend.baudrate) if cfg.backend.uart == "pty" else QueuePort(link)
        )
        try:
            return _drive(maze, cfg, task, planner, tables, rng, recorder, world, link, port)
        finally:
            port.close()
    finally:
        harness.close()


def _drive(
    maze: Maze,
    cfg: RunConfig,
    task: Task,
    planner: RoutePlanner,
    tables: ControlTables,
    rng: np.random.Generator,
    recorder: Recorder | None,
    world: LockStep,
    link: SimLink,
    port: QueuePort | PtyPort,
) -> DriveResult:
    (camera_rng,) = rng.spawn(1)
    pose_source = SimulatedPoseSource(world.sim.truth, cfg.sensors.camera, camera_rng)
    if recorder is not None:
        if port.path is not None:
            recorder.write_event(0, "uart", f"the firmware's UART is on {port.path}")
        recorder.write_maze(maze)
        recorder.write_robot_model(
            (cfg.robot.body_length_m, cfg.robot.body_width_m, cfg.robot.body_height_m)
        )
    session = new_session(
        cfg, task, planner, port, pose_source, expected_identity(tables, cfg), recorder
    )
    result = DriveResult("timeout", 0.0, task.start, 0, 0, 0)
    # The session's own limit ends the run at max_sim_time_s; then it waits for the stop's
    # acknowledgement. This bound only guards against a session that never ends.
    max_steps = round((cfg.backend.max_sim_time_s + 2 * STOP_GRACE_S) / world.dt_s)
    progress = RunProgress(cfg.backend.max_sim_time_s)
    wall_next = time.perf_counter() + PROGRESS_EVERY_S
    started = False
    collision: str | None = None
    for _step in range(max_steps):
        world.step()
        t_s = world.t_s
        link.pump(t_s)
        truth = world.sim.truth()
        for frame, out in world.take_ticks():
            tick_ns = _ns(frame.t_s)
            result.trajectory.append(truth)
            if recorder is not None:
                recorder.write_pose(tick_ns, truth, nearest_cell(truth.x_m, truth.y_m))
            for event in out.events:
                if event.type == "border_detected":
                    result.borders.append(truth)
                    result.border_times_s.append(frame.t_s)
                elif event.type == "plan_request":
                    result.plan_requests.append(truth)
            started = True  # the firmware is up: its first tick ran
        if started and not session.step(t_s):
            break
        collisions = world.sim.collisions
        if collisions and collision is None:
            for hit in collisions:
                result.collision_points.append((hit.x_m, hit.y_m))
                if recorder is not None:
                    where = f"{hit.hit} at ({hit.x_m:.3f}, {hit.y_m:.3f}) m"
                    recorder.write_event(_ns(hit.t_s), "collision", where)
            first = collisions[0]
            collision = f"hit a {first.hit} at ({first.x_m:.3f}, {first.y_m:.3f}) m"
            break  # as on the sim backend: the run ends at its first contact
        progress.advance(min(t_s, cfg.backend.max_sim_time_s))
        if time.perf_counter() > wall_next:
            wall_next += PROGRESS_EVERY_S
            progress_log.info("  ... sim %6.1f s, %s (simavr)", t_s, session.state)
    progress.close()
    truth = world.sim.truth()
    outcome = session.result
    result.outcome = "collision" if collision else outcome.outcome
    result.detail = collision or outcome.detail
    result.sim_time_s = world.t_s
    result.final_cell = nearest_cell(truth.x_m, truth.y_m)
    result.frames = outcome.frames
    result.replans = outcome.replans
    result.collisions = len(world.sim.collisions)
    result.plans = outcome.plans
    result.link = {
        **outcome.link,
        "telemetry_frames": outcome.frames,
        "telemetry_skipped_ticks": outcome.skipped_ticks,
        "firmware_ticks": len(result.trajectory),
        "robot_resets": outcome.robot_resets,
        "uart_dropped": world.harness.counters()["uart_dropped"],
        **link.counters(),
        "camera_final_cell": None if outcome.final_cell is None else list(outcome.final_cell),
    }
    return result
