"""The simulated world, stepped one control period at a time.

Each ``step_control`` holds a motor command for one control period (1 / loop_rate_hz),
advances the physics in ``physics_rate_hz`` substeps, polls the encoders on the main loop's
schedule, and reads the reflective sensors and the magnetometer once, at the period's end:
that reading is the ``SensorFrame`` the controller sees next. The reads block the main
loop: the encoders are next polled when they are done. Sensor rays are cast only
then, never per substep. All randomness comes from the generator passed in, in a fixed
order, so one seed gives bit-identical frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.frozen import field_names
from mazebot_lab.geometry import Cell, Heading, Pose, cell_centre_m
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import NO_LIMIT, MotorCommand, SensorFrame
from mazebot_lab.sim import _kernels, rays
from mazebot_lab.sim.body import BODY_POSITION_FN, Collision, RobotBody
from mazebot_lab.sim.camera import CameraReading, observe, observe_drawn
from mazebot_lab.sim.encoders import (
    EncoderState,
    disc_pins,
    poll,
    poll_times_s,
    pulse_m,
)
from mazebot_lab.sim.magnetometer import Magnetometer
from mazebot_lab.sim.motors import MotorState, check_command, check_motor_config, motor_steps
from mazebot_lab.sim.reflectance import ReflectanceArray
from mazebot_lab.sim.world import build_space

MAX_SUBSTEPS = 1024  # physics steps in one control period (_kernels.c MAX_SUBSTEPS)
# A period's motor and encoder state as _kernels.Period takes and answers it: both rim
# speeds (m/s), both wheels' travel (m), the left encoder's pin and count, the right's.
PeriodState = tuple[float, float, float, float, int, int, int, int]
REST_STATE: PeriodState = (0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0)
# SensorFrame's fields, in order (the compiled step makes its frames from them in C).
FRAME_FIELDS = field_names(SensorFrame)


def _substeps(physics_rate_hz: float, loop_rate_hz: float) -> int:
    ratio = physics_rate_hz / loop_rate_hz
    substeps = round(ratio)
    if substeps < 1 or abs(ratio - substeps) > 1e-9:
        raise ConfigError(
            f"backend.physics_rate_hz {physics_rate_hz} must be a whole multiple of "
            f"controller.loop_rate_hz {loop_rate_hz}"
        )
    if substeps > MAX_SUBSTEPS:
        raise ConfigError(
            f"backend.physics_rate_hz {physics_rate_hz} is more than {MAX_SUBSTEPS} physics "
            f"steps a control period at controller.loop_rate_hz {loop_rate_hz}"
        )
    return substeps


def _quantise(td_us: tuple[float, ...]) -> tuple[int, int, int, int]:
    a, b, c, d = (round(v) for v in td_us)
    return (a, b, c, d)


class Simulator:
    """The robot in a maze: motors, body, encoders, reflective sensors, magnetometer, camera."""

    def __init__(self, maze: Maze, cfg: RunConfig, rng: np.random.Generator):
        self.maze = maze
        self.cfg = cfg
        self.rng = rng
        check_motor_config(cfg.robot.motors)
        self.substeps = _substeps(cfg.backend.physics_rate_hz, cfg.controller.loop_rate_hz)
        self.dt_s = 1.0 / cfg.backend.physics_rate_hz
        camera_hz = cfg.sensors.camera.rate_hz
        if not camera_hz > 0:
            raise ConfigError(f"sensors.camera.rate_hz {camera_hz} must be positive")
        # A camera frame is taken at the first control tick at or after it falls due.
        self.pulse_m = pulse_m(cfg.robot.wheel_diameter_m, cfg.robot.encoder_counts_per_rev)
        self.segments_per_m = 1.0 / self.pulse_m  # disc segments per metre of rim travel
        slip = cfg.sensors.encoders.slip
        if not 0.0 <= slip < 1.0:
            raise ConfigError(f"sensors.encoders.slip {slip} must be in [0, 1)")
        self._ground_share = 1.0 - slip  # of the rim's travel, what the body moves
        self.reflectance = ReflectanceArray(
            cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng
        )
        self.magnetometer = Magnetometer(
            maze, cfg.landmarks, cfg.sensors.magnetometer, cfg.robot, rng
        )
        # Substep times within a control period, and a scratch row for a wheel's travel.
        self._offsets_s = np.arange(self.substeps + 1) * self.dt_s
        self._path_m = np.zeros(self.substeps + 1)
        # The most pulses a wheel can count in one control period (at full speed, plus one
        # for the disc's phase): a limit farther away than this cannot be reached in it.
        motors = cfg.robot.motors
        top_mps = (
            motors.max_wheel_speed_mps
            * max(motors.battery_level, 1.0)
            * max(motors.left_gain, motors.right_gain, 1.0)
        )
        self._max_pulses_per_period = (
            math.ceil(top_mps * self.substeps * self.dt_s * self.segments_per_m) + 1
        )
        self._body: RobotBody | None = None
        self._period: _kernels.Period | None = None  # made with the body, at reset
        self._compiled_step = False  # step_control in one call (_step_compiled)
        self._pose: Pose | None = None  # the pose the last compiled step ended in
        self._camera: CameraReading | None = None

    # The period's state is held by the Period kernel (made at reset), which steps it in
    # _step_compiled without a Python call; until reset, the state at rest.

    def _held(self) -> _kernels.Period:
        if self._period is None:
            raise RuntimeError("Simulator.reset(start, heading) must come before stepping")
        return self._period

    @property
    def _state(self) -> PeriodState:
        """The motors' rim speeds, each wheel's signed rim travel (disc phase included) and
        the encoders' pins and counts, as Period takes them (read and set as _motor,
        _travel_m and _encoders)."""
        return REST_STATE if self._period is None else self._period.state

    @_state.setter
    def _state(self, state: Sequence[Any]) -> None:
        self._held().state = state

    @property
    def _step_index(self) -> int:
        """Physics steps since reset."""
        return 0 if self._period is None else self._period.step_index

    @_step_index.setter
    def _step_index(self, steps: int) -> None:
        self._held().step_index = steps

    @property
    def _polls_resume_s(self) -> float:
        """When the main loop came back from the last sensor read."""
        return 0.0 if self._period is None else self._period.resume_s

    @_polls_resume_s.setter
    def _polls_resume_s(self, t_s: float) -> None:
        self._held().resume_s = t_s

    @property
    def _camera_frames(self) -> int:
        """Camera frames taken since reset."""
        return 0 if self._period is None else self._period.camera_frames

    @_camera_frames.setter
    def _camera_frames(self, frames: int) -> None:
        self._held().camera_frames = frames

    @property
    def t_s(self) -> float:
        return self._step_index * self.dt_s

    @property
    def _motor(self) -> MotorState:
        return MotorState(self._state[0], self._state[1])

    @_motor.setter
    def _motor(self, motor: MotorState) -> None:
        self._state = (motor.left_mps, motor.right_mps, *self._state[2:])

    @property
    def _travel_m(self) -> tuple[float, float]:
        return (self._state[2], self._state[3])

    @_travel_m.setter
    def _travel_m(self, travel_m: tuple[float, float]) -> None:
        s = self._state
        self._state = (s[0], s[1], travel_m[0], travel_m[1], s[4], s[5], s[6], s[7])

    @property
    def _encoders(self) -> tuple[EncoderState, EncoderState]:
        s = self._state
        return (EncoderState(s[4], s[5]), EncoderState(s[6], s[7]))

    @_encoders.setter
    def _encoders(self, encoders: tuple[EncoderState, EncoderState]) -> None:
        (left, right), s = encoders, self._state
        self._state = (s[0], s[1], s[2], s[3], left.pin, left.count, right.pin, right.count)

    @property
    def body(self) -> RobotBody:
        if self._body is None:
            raise RuntimeError("Simulator.reset(start, heading) must come before stepping")
        return self._body

    @property
    def collisions(self) -> list[Collision]:
        return self.body.collisions

    def reset(self, start: Cell, heading: Heading) -> SensorFrame:
        """Power on at rest at the centre of ``start`` facing ``heading``; the first frame."""
        self.maze.check_cell(start, "start")
        space = build_space(self.maze, self.cfg.maze.partition_thickness_m)
        self._body = RobotBody(space, self.cfg.robot)
        x_m, y_m = cell_centre_m(start)
        self._body.place(Pose(x_m, y_m, heading.theta_rad))
        self._pose = None
        motors = self.cfg.robot.motors
        self._period = self._body.period_kernel(
            (
                self.substeps,
                self.dt_s,
                self._body.half_track_m,
                self._ground_share,
                motors.dead_zone_duty,
                motors.max_wheel_speed_mps * motors.battery_level,
                motors.left_gain,
                motors.right_gain,
                math.exp(-self.dt_s / motors.time_constant_s),
                math.exp(-self.dt_s / motors.coast_time_constant_s),
                self.segments_per_m,
                self.cfg.sensors.encoders.poll_rate_hz,
                self._max_pulses_per_period,
            )
        )
        # at rest, no steps since reset (the new Period's state is all zeros)
        self._step_index = 0
        self._motor = MotorState()
        # The discs stop wherever they stopped last time.
        phase_l, phase_r = self.rng.uniform(0.0, self.pulse_m, 2)
        self._travel_m = (float(phase_l), float(phase_r))
        pins = disc_pins(np.array(self._travel_m), self.segments_per_m)
        self._encoders = (EncoderState(int(pins[0])), EncoderState(int(pins[1])))
        # the usual reading (emitters on, steady light): the whole step in one call
        self._compiled_step = self.reflectance.steady_on
        if self._compiled_step:
            optics = self.reflectance.steady_on_optics(space)
            boxes = rays.boxes_of(space).compiled
            self._period.set_sensing(
                BODY_POSITION_FN, optics, boxes, *self.magnetometer.sensing_args()
            )
            self._period.set_random(self.rng.bit_generator)
            self._period.set_frames(
                SensorFrame,
                FRAME_FIELDS,
                Pose,
                self.cfg.sensors.camera.rate_hz,
                self.cfg.sensors.magnetometer.read_time_us,
            )
        self._camera = observe(self._body.pose(), 0.0, self.cfg.sensors.camera, self.rng)
        self._camera_frames = 1  # frames taken since reset, the first at t = 0
        return self._sense()

    def step_control(self, cmd: MotorCommand) -> SensorFrame:
        """Hold ``cmd`` for one control period; the frame sensed at its end.

        A pulse limit the wheels can reach in this period is applied as the main loop does
        it: the period runs one physics step at a time and a wheel's duty drops to 0 after
        the step in which its count reached the limit (the loop polls far faster than
        the physics steps, so the cut is at most one step late).
        """
        if self._compiled_step:  # which checks the command as check_command does
            return self._step_compiled(cmd)
        check_command(cmd)
        return self._step_python(cmd)

    def _step_python(self, cmd: MotorCommand) -> SensorFrame:
        """``step_control`` through ``_run_period`` and ``_sense`` (every mode and
        lighting; with their references, the reference of ``_step_compiled``)."""
        self._pose = None
        self._run_period(cmd)
        frames_due = math.floor(self.t_s * self.cfg.sensors.camera.rate_hz + 1e-6) + 1
        if frames_due > self._camera_frames:
            self._camera = observe(self.body.pose(), self.t_s, self.cfg.sensors.camera, self.rng)
            self._camera_frames = frames_due
        return self._sense()

    def _step_compiled(self, cmd: MotorCommand) -> SensorFrame:
        """``step_control`` in one C call (``_kernels.Period.step_frame``, from and to the
        state the Period holds: the command checked as ``check_command`` checks it, the
        period, then the reflective sensors and the magnetometer at its end; the frame and
        the pose made there), its random numbers drawn there from the run's bit generator
        in the order the Python step draws them: the camera's (when a frame falls due; the
        physics draws none), the reflectance's, the magnetometer's."""
        if self._period is None:
            raise RuntimeError("Simulator.reset(start, heading) must come before stepping")
        frame, pose, camera_z = self._period.step_frame(cmd)
        self._pose = pose
        if camera_z is not None:
            self._camera = observe_drawn(pose, frame.t_s, self.cfg.sensors.camera, camera_z)
        return frame  # type: ignore[no-any-return]  # step_frame makes a SensorFrame

    def _run_period(self, cmd: MotorCommand) -> None:
        """The period's motors, physics steps and encoder polls, in C (``_kernels.Period``;
        ``_run_period_reference`` is the same through ``_advance``)."""
        if self._period is None:
            raise RuntimeError("Simulator.reset(start, heading) must come before stepping")
        self._take_period_state(self._period.run(*self._period_args(cmd)))

    def _period_args(self, cmd: MotorCommand) -> tuple[Any, ...]:
        """``Period.run``'s arguments: the command, then the state the period starts from."""
        c = cmd
        return (
            c.duty_left, c.duty_right, c.dir_left, c.dir_right,
            c.stop_left_at, c.stop_right_at, c.stop_sum_at,
            *self._state, self._step_index, self._polls_resume_s,
        )  # fmt: skip

    def _take_period_state(self, state: Sequence[Any]) -> tuple[int, int]:
        """The state ``Period.run`` ends the period in; the encoder totals."""
        self._state = tuple(state[:8])
        self._step_index = state[8]
        return state[5], state[7]

    def _run_period_reference(self, cmd: MotorCommand) -> None:
        """``_run_period`` in Python, through ``_advance`` (the reference it is tested
        against)."""
        if cmd.has_limits and self._limit_in_reach(cmd):
            for _ in range(self.substeps):
                left, right = self._encoders[0].count, self._encoders[1].count
                self._advance(cmd.cut(left, right), 1)
        else:
            self._advance(cmd, self.substeps)

    def _limit_in_reach(self, cmd: MotorCommand) -> bool:
        """Whether a limit of ``cmd`` may be reached (or already is) within one period."""
        left, right = self._encoders[0].count, self._encoders[1].count
        reach = self._max_pulses_per_period
        return (
            NO_LIMIT < cmd.stop_left_at <= left + reach
            or NO_LIMIT < cmd.stop_right_at <= right + reach
            or NO_LIMIT < cmd.stop_sum_at <= left + right + 2 * reach
        )

    def _advance(self, cmd: MotorCommand, steps: int) -> None:
        """Hold ``cmd`` for ``steps`` physics steps and poll the encoders over them."""
        body = self.body
        t0_s = self.t_s
        left_mps, right_mps = motor_steps(self._motor, cmd, self.dt_s, steps, self.cfg.robot.motors)
        body.t_s = t0_s
        share = self._ground_share
        if share == 1.0:
            body.drive(left_mps, right_mps, self.dt_s)
        else:
            body.drive([v * share for v in left_mps], [v * share for v in right_mps], self.dt_s)
        self._step_index += steps
        self._motor = MotorState(left_mps[-1], right_mps[-1])
        self._poll_encoders(t0_s, left_mps, right_mps)

    def _poll_encoders(self, t0_s: float, rim_left: list[float], rim_right: list[float]) -> None:
        """Poll both encoders over the period just run (rim speeds per substep, m/s), in C
        (``_kernels.poll_encoder``, one call a wheel; ``_poll_encoders_reference`` is the
        same in Python and numpy)."""
        dt_s, per_m, t1_s = self.dt_s, self.segments_per_m, self.t_s
        rate_hz = self.cfg.sensors.encoders.poll_rate_hz
        resume_s = self._polls_resume_s
        (left_m, right_m), (left, right) = self._travel_m, self._encoders
        left_m, pin_l, count_l = _kernels.poll_encoder(
            rim_left, dt_s, left_m, per_m, left.pin, left.count,
            t0_s, t1_s, rate_hz, resume_s,
        )  # fmt: skip
        right_m, pin_r, count_r = _kernels.poll_encoder(
            rim_right, dt_s, right_m, per_m, right.pin, right.count,
            t0_s, t1_s, rate_hz, resume_s,
        )  # fmt: skip
        self._travel_m = (left_m, right_m)
        self._encoders = (EncoderState(pin_l, count_l), EncoderState(pin_r, count_r))

    def _poll_encoders_reference(
        self, t0_s: float, rim_left: list[float], rim_right: list[float]
    ) -> None:
        """``_poll_encoders`` written in Python and numpy (the reference it is tested
        against)."""
        dt_s = self.dt_s
        per_m = self.segments_per_m
        travel_m = list(self._travel_m)
        states = list(self._encoders)
        for i, rim_mps in enumerate((rim_left, rim_right)):
            start_m = travel_m[i]
            end_m = start_m + sum(rim_mps) * dt_s
            if min(rim_mps) >= 0.0 or max(rim_mps) <= 0.0:
                low_m, high_m = min(start_m, end_m), max(start_m, end_m)  # one way
            else:
                reach_m = sum(map(abs, rim_mps)) * dt_s
                low_m, high_m = start_m - reach_m, start_m + reach_m
            segment = math.floor(low_m * per_m)
            if segment == math.floor(high_m * per_m) and (segment & 1) == states[i].pin:
                # No segment edge passed, and the last poll saw the pin as it is: nothing
                # to count (most periods). An edge just after the last poll of the period
                # before is counted by this period's polls.
                travel_m[i] = end_m
                continue
            steps = len(rim_mps)
            path_m = self._path_m[: steps + 1]  # the wheel's travel at the step boundaries
            path_m[0] = 0.0
            path_m[1:] = rim_mps
            np.cumsum(path_m, out=path_m)
            path_m *= dt_s
            path_m += start_m
            polls_s = (
                poll_times_s(
                    t0_s,
                    self.t_s,
                    self.cfg.sensors.encoders.poll_rate_hz,
                    self._polls_resume_s,
                )
                - t0_s
            )
            offsets_s = self._offsets_s[: steps + 1]
            states[i] = poll(states[i], disc_pins(np.interp(polls_s, offsets_s, path_m), per_m))
            travel_m[i] = float(path_m[-1])
        self._travel_m = (travel_m[0], travel_m[1])
        self._encoders = (states[0], states[1])

    def _sense(self) -> SensorFrame:
        """The frame read at the body's pose, through ``ReflectanceArray.read`` (every mode
        and lighting; the reference the compiled step's reading is tested against)."""
        pose = self.body.pose()
        t_s = self.t_s
        reflectance = self.reflectance.read(self.body.space, pose, t_s, self.rng)
        x_uT, y_uT, z_uT = self.magnetometer.read(pose, self.rng)
        off = reflectance.off_td_us
        # The main loop polls the encoders again once these reads are done.
        read_us = reflectance.read_time_us + self.cfg.sensors.magnetometer.read_time_us
        self._polls_resume_s = t_s + read_us * 1e-6
        return SensorFrame(
            t_s=t_s,
            td_us=_quantise(reflectance.td_us),
            mag_uT=(float(x_uT), float(y_uT), float(z_uT)),
            enc_left=self._encoders[0].count,
            enc_right=self._encoders[1].count,
            td_off_us=None if off is None else _quantise(off),
        )

    def truth(self) -> Pose:
        """The robot's true pose (body centre, maze frame)."""
        pose = self._pose  # the compiled step's, read where the period ended
        return pose if pose is not None else self.body.pose()

    def camera(self) -> CameraReading | None:
        """The camera's newest frame if one was taken since the last call, else None."""
        reading, self._camera = self._camera, None
        return reading
