"""The compiled kernels (sim/_kernels.c) against the numpy and pymunk code they replace.

Each kernel is checked side by side with its reference on the same inputs: the reflective
sensors' currents and timer, the magnetometer's dipole sum, a ray's trace and the physics
steps. The reflectance (at the paper's 5 rays a beam), trace and physics do the same
operations in the same order, so they agree exactly; the dipole sum, and a beam of 8 rays
or more, add in another order than numpy does, so they agree to the last digit.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from composed import compose_run
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, Heading, Pose, cell_centre_m
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import MotorCommand, SensorFrame
from mazebot_lab.sim import _kernels, rays
from mazebot_lab.sim.body import RobotBody
from mazebot_lab.sim.encoders import EncoderState
from mazebot_lab.sim.magnetometer import dipole_field_uT
from mazebot_lab.sim.motors import check_command
from mazebot_lab.sim.simulator import FRAME_FIELDS, Simulator
from mazebot_lab.sim.world import build_space

LABS = ("lab1", "lab3", "lab5")


def simulator(maze_name: str, *overrides: str, seed: int = 0) -> Simulator:
    cfg = compose_run([f"maze={maze_name}", *overrides])
    maze = load_maze(cfg.maze, Path("."), cfg.camera)
    sim = Simulator(maze, cfg, np.random.default_rng(seed))
    sim.reset(maze.start or (0, 0), Heading.N)
    return sim


def random_poses(maze: Maze, rng: np.random.Generator, n: int) -> list[Pose]:
    """Poses anywhere on the floor, walls and posts included (a sensor may start inside)."""
    return [
        Pose(
            float(rng.uniform(0.0, maze.width * CELL_M)),
            float(rng.uniform(0.0, maze.height * CELL_M)),
            float(rng.uniform(-math.pi, math.pi)),
        )
        for _ in range(n)
    ]


@pytest.mark.parametrize("maze_name", LABS)
def test_reflected_current_is_the_numpy_models(maze_name: str) -> None:
    sim = simulator(maze_name)
    optics, space = sim.reflectance, sim.body.space
    rng = np.random.default_rng(7)
    seen_glint = 0
    for pose in random_poses(sim.maze, rng, 400):
        z = rng.standard_normal(4)
        compiled = np.array(optics.reflected_current(space, pose, z.tolist()))
        x, y, beam = optics.sensor_origins(pose)
        reference = optics.reference_current(space, x, y, beam, z)
        np.testing.assert_array_equal(compiled, reference, err_msg=f"{pose}")
        # the glint changes the current with z; a pose where it shows tests that part
        other = np.array(optics.reflected_current(space, pose, (z + 1.0).tolist()))
        seen_glint += int(np.any(other != compiled))
    assert seen_glint > 10  # posts' glint seen at some of the poses


def test_reflected_current_with_a_wide_narrow_beam_and_one_ray() -> None:
    for overrides in (
        ("sensors.reflectance.n_rays=1",),
        ("sensors.reflectance.n_rays=9", "sensors.reflectance.beam_half_angle_rad=0.6"),
        ("sensors.reflectance.max_range_m=0.9",),
    ):
        sim = simulator("lab3", *overrides)
        optics, space = sim.reflectance, sim.body.space
        rng = np.random.default_rng(3)
        for pose in random_poses(sim.maze, rng, 150):
            z = rng.standard_normal(4)
            x, y, beam = optics.sensor_origins(pose)
            # numpy sums 8 or more rays pairwise, the kernel in turn: a last-digit difference
            np.testing.assert_allclose(
                np.array(optics.reflected_current(space, pose, z.tolist())),
                optics.reference_current(space, x, y, beam, z),
                rtol=1e-14,
                atol=0.0,
                err_msg=f"{overrides} {pose}",
            )


def test_digitise_is_the_numpy_timer() -> None:
    sim = simulator("lab3")
    optics = sim.reflectance
    cfg = optics.cfg
    rng = np.random.default_rng(11)
    edge = [0.0, 1e-9, cfg.timeout_us, cfg.timeout_us - 1e-9, math.inf, 3.9, 4.0, 1999.0]
    for i in range(500):
        td = rng.uniform(0.0, 1.2 * cfg.timeout_us, 4) if i % 5 else rng.choice(edge, 4)
        draws = np.random.default_rng(i)
        z = draws.standard_normal(4)
        phase = draws.uniform(0.0, cfg.resolution_us, 4)
        compiled = optics._digitise(td.tolist(), np.random.default_rng(i))
        np.testing.assert_array_equal(
            np.array(compiled), optics.reference_digitise(td, z, phase), err_msg=f"{td}"
        )


@pytest.mark.parametrize("landmarks", ["type_a", "type_b"])
def test_dipole_sum_is_the_numpy_sum_to_rounding(landmarks: str) -> None:
    sim = simulator("lab3", f"landmarks={landmarks}")
    dipoles = sim.magnetometer.dipoles
    rng = np.random.default_rng(5)
    for _ in range(300):
        point = np.array([rng.uniform(0.0, 0.72), rng.uniform(0.0, 0.72), rng.uniform(0.005, 0.05)])
        reference = dipole_field_uT(point[None, :], dipoles)[0]
        compiled = _kernels.dipole_field_uT(dipoles.position_m, dipoles.moment_Am2, *point.tolist())
        np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-9)


def test_magnetometer_reading_is_its_array_field_plus_noise_to_rounding() -> None:
    sim = simulator("lab3", "sensors.magnetometer.noise_uT=0")
    rng = np.random.default_rng(2)
    for pose in random_poses(sim.maze, rng, 200):
        read = sim.magnetometer.read(pose, np.random.default_rng(0))
        lim = sim.magnetometer.cfg.range_uT
        field = sim.magnetometer.field_uT(
            np.array([[pose.x_m, pose.y_m]]), np.array([pose.theta_rad])
        )
        np.testing.assert_allclose(read, np.clip(field[0], -lim, lim), rtol=1e-12, atol=1e-9)


def test_a_rays_trace_is_the_slab_trace() -> None:
    sim = simulator("lab5")
    boxes = rays.boxes_of(sim.body.space)
    rng = np.random.default_rng(9)
    wide = math.ceil((0.4 + rays.ORIGIN_SPREAD_M) / CELL_M)
    for _ in range(300):
        x0, y0 = rng.uniform(0.0, 0.9, 2)
        n = 6
        xs = x0 + rng.uniform(-0.05, 0.05, n)
        ys = y0 + rng.uniform(-0.05, 0.05, n)
        xs[0], ys[0] = x0, y0
        angles = rng.uniform(-math.pi, math.pi, n)
        angles[1] = 0.0  # along an axis: the slab's guard against 1 / 0
        angles[2] = math.pi / 2
        traced = boxes.trace(xs, ys, angles, 0.4)
        for i in range(n):
            dist, material, cos_inc = boxes.compiled.trace(
                float(xs[i]), float(ys[i]), float(angles[i]), float(x0), float(y0), 0.4, wide
            )
            assert (dist, material, cos_inc) == (
                float(traced.distance_m[i]),
                int(traced.material[i]),
                float(traced.cos_incidence[i]),
            )


def test_physics_steps_are_pymunks_steps() -> None:
    """The compiled loop and pymunk's Python API drive two robots along the same path,
    into a wall and along it: the same poses, speeds and collisions, exactly."""
    cfg = compose_run(["maze=lab3"])
    maze = load_maze(cfg.maze, Path("."), cfg.camera)
    robots = []
    for _ in range(2):
        robot = RobotBody(build_space(maze), cfg.robot)
        robot.place(Pose(*cell_centre_m(maze.start or (0, 0)), Heading.N.theta_rad))
        robots.append(robot)
    compiled, reference = robots
    dt_s = 1.0 / cfg.backend.physics_rate_hz
    rng = np.random.default_rng(4)
    for _ in range(300):  # 15 s of random wheel speeds: it hits walls
        left = rng.uniform(-0.1, 0.4, 10).tolist()
        right = rng.uniform(-0.1, 0.4, 10).tolist()
        assert compiled.drive(left, right, dt_s) == reference.drive_reference(left, right, dt_s)
        assert compiled.pose() == reference.pose()
        assert compiled.t_s == reference.t_s
    assert compiled.collisions == reference.collisions
    assert len(compiled.collisions) > 0


def test_bad_kernel_input_is_a_clear_error() -> None:
    sim = simulator("lab3")
    params = list(sim.reflectance.optics_params())
    with pytest.raises(ValueError, match="optics"):
        _kernels.Optics(params[:-1])
    with pytest.raises(ValueError, match="optics"):
        _kernels.Optics([1000.0, *params[1:]])
    ones = np.ones(3)
    with pytest.raises(ValueError, match="hi_y must be 3 float64"):
        _kernels.Boxes(ones, ones, ones, np.ones(2), np.ones(3, np.int64), CELL_M)
    with pytest.raises(ValueError, match="material must be 3 int64"):
        _kernels.Boxes(ones, ones, ones, ones, ones, CELL_M)
    with pytest.raises(ValueError, match="cell_m"):
        _kernels.Boxes(ones, ones, ones, ones, np.ones(3, np.int64), 0.0)
    with pytest.raises(ValueError, match="N x 3"):
        _kernels.dipole_field_uT(np.ones(4), np.ones(4), 0.0, 0.0, 0.0)
    with pytest.raises(TypeError, match="digitise"):
        _kernels.digitise(1.0, 2.0)
    clock = np.zeros(1)
    with pytest.raises(ValueError, match="rim must hold 1 to 1024 speeds, not 0"):
        _kernels.poll_encoder([], 0.005, 0.0, 100.0, 0, 0, 0.0, 0.05, 1000.0, 0.0)
    with pytest.raises(ValueError, match="left must hold 1 to 1024 speeds, not 1025"):
        _kernels.drive([1] * 6, 1, 1, 1, [0.0] * 1025, [0.0] * 1025, 0.005, 0.05, clock)
    with pytest.raises(ValueError, match="as many speeds"):
        _kernels.drive([1] * 6, 1, 1, 1, [0.0] * 3, [0.0] * 2, 0.005, 0.05, clock)


def test_more_physics_steps_a_period_than_the_kernels_take_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match=r"backend\.physics_rate_hz 40000"):
        simulator("lab3", "backend.physics_rate_hz=40000")


def test_on_and_off_mode_reads_through_the_kernels() -> None:
    sim = simulator("lab3", "sensors.reflectance.mode=on_and_off", "lighting=sunlight")
    frames = [sim.step_control(MotorCommand(90, 90, 1, 1)) for _ in range(5)]
    assert all(f.td_off_us is not None for f in frames)
    assert all(0 <= td <= 2000 for f in frames for td in (*f.td_us, *(f.td_off_us or ())))


@pytest.mark.parametrize("poll_rate_hz", [200, 1000, 20000])
def test_encoder_polling_is_the_numpy_polling(poll_rate_hz: int) -> None:
    sim = simulator("lab3", f"sensors.encoders.poll_rate_hz={poll_rate_hz}")
    rng = np.random.default_rng(poll_rate_hz)
    counted = 0
    for i in range(600):
        steps = int(rng.integers(1, sim.substeps + 1))
        sim._step_index = int(rng.integers(steps, 10_000))
        t0_s = (sim._step_index - steps) * sim.dt_s
        # forward, backward, stalled, or turning back within the period
        kind = i % 4
        base = rng.uniform(-0.5, 0.5, 2)
        rims = [
            (np.full(steps, b) if kind < 2 else b * np.cos(np.linspace(0, 3, steps))).tolist()
            if kind != 2
            else [0.0] * steps
            for b in base
        ]
        travel = tuple(float(v) for v in rng.uniform(-2.0, 2.0, 2))
        state = tuple(
            EncoderState(int(rng.integers(0, 2)), int(rng.integers(0, 500))) for _ in "lr"
        )
        resume = t0_s + float(rng.uniform(-0.01, 0.003))
        results = []
        for method in (sim._poll_encoders, sim._poll_encoders_reference):
            sim._travel_m, sim._encoders, sim._polls_resume_s = travel, state, resume
            method(t0_s, rims[0], rims[1])
            results.append((sim._travel_m, sim._encoders))
        assert results[0] == results[1], (i, rims, travel, state)
        counted += sum(s.count for s in results[0][1]) - sum(s.count for s in state)
    assert counted > 100  # pulses were counted, not only the quiet periods' shortcut


def _random_command(rng: np.random.Generator, sim: Simulator, limited: bool) -> MotorCommand:
    """Random duties and directions; if ``limited``, one pulse limit near the counts (reached
    within the period, or just after)."""
    duty = rng.integers(0, 256, 2)
    rd = rng.integers(0, 2, 2)
    left, right = sim._encoders[0].count, sim._encoders[1].count
    limits = [-1, -1, -1]
    if limited:
        which = int(rng.integers(0, 3))
        limits[which] = (left, right, left + right)[which] + int(rng.integers(0, 6))
    return MotorCommand(int(duty[0]), int(duty[1]), int(rd[0]), int(rd[1]), *limits)


def _period_state(sim: Simulator) -> tuple[object, ...]:
    return (sim._motor, sim._travel_m, sim._encoders, sim._step_index, sim.truth(), sim.body.t_s)


@pytest.mark.parametrize(
    "overrides",
    [(), ("sensors.encoders.slip=0.1",), ("backend.physics_rate_hz=1000",), ("lighting=office",)],
)
def test_a_compiled_period_is_the_python_period(overrides: tuple[str, ...]) -> None:
    """Two simulators held side by side, one stepped by ``_kernels.Period`` and one by the
    Python period (``_advance``, pulse limits one step at a time): the same motor speeds,
    wheel travel, encoder counts, poses, clock and collisions after every period, through
    random commands with and without pulse limits, into walls."""
    compiled, reference = simulator("lab3", *overrides), simulator("lab3", *overrides)
    rng = np.random.default_rng(11)
    limited = 0
    for i in range(400):
        cmd = _random_command(rng, compiled, limited=i % 3 > 0)
        limited += cmd.has_limits and compiled._limit_in_reach(cmd)
        compiled._run_period(cmd)
        reference._run_period_reference(cmd)
        assert _period_state(compiled) == _period_state(reference), (i, cmd)
        # both read the same frame, so the encoders' next polls start from the same time
        compiled._sense()
        reference._sense()
    assert compiled.collisions == reference.collisions
    assert len(compiled.collisions) > 0
    assert limited > 100  # the one-step-at-a-time path ran, not only whole periods


def test_bad_period_input_is_a_clear_error() -> None:
    sim = simulator("lab3")
    body = sim.body
    good = [10, 0.005, 0.05, 1.0, 25, 0.4, 1.0, 1.0, 0.9, 0.95, 400.0, 1000.0, 5]
    with pytest.raises(ValueError, match="13 numbers"):
        body.period_kernel(good[:-1])
    with pytest.raises(ValueError, match="substeps must be a whole number from 1 to 1024"):
        body.period_kernel([2000, *good[1:]])
    with pytest.raises(ValueError, match="clock must be one writable float64"):
        _kernels.Period([1] * 6, 1, 1, 1, np.zeros(2), good)
    with pytest.raises(TypeError, match="run takes 17 arguments"):
        body.period_kernel(good).run(1, 2, 3)


@pytest.mark.parametrize(
    "overrides",
    [("sensors.reflectance.mode=on_and_off",), ("lighting=sunlight",), ("lighting=office",)],
)
def test_other_readings_take_the_python_path(overrides: tuple[str, ...]) -> None:
    assert not simulator("lab3", *overrides).reflectance.steady_on


@pytest.mark.parametrize(
    "overrides",
    [
        (),
        ("lighting=dark",),
        ("sensors.encoders.slip=0.1",),
        ("sensors.camera.rate_hz=20",),
        ("sensors.reflectance.n_rays=1",),
        ("sensors.reflectance.read_noise_us=6",),
    ],
)
def test_a_compiled_step_is_the_python_step(overrides: tuple[str, ...]) -> None:
    """``step_control`` in one call (``_kernels.Period.step_frame``) against the Python step
    through the references (``_run_period_reference``, the camera, ``_sense``),
    from one seed: the same frames, camera frames, state and collisions after every
    period, through random commands with and without pulse limits, into walls."""
    compiled, reference = simulator("lab3", *overrides), simulator("lab3", *overrides)
    assert compiled._compiled_step
    reference._compiled_step = False
    reference._run_period = reference._run_period_reference  # type: ignore[method-assign]
    rng = np.random.default_rng(5)
    cameras = 0
    for i in range(400):
        cmd = _random_command(rng, compiled, limited=i % 3 > 0)
        assert compiled.step_control(cmd) == reference.step_control(cmd), (i, cmd)
        assert _period_state(compiled) == _period_state(reference), i
        assert compiled._polls_resume_s == reference._polls_resume_s
        seen = compiled.camera()
        assert seen == reference.camera()
        cameras += seen is not None
    assert compiled.collisions == reference.collisions
    assert len(compiled.collisions) > 0
    assert cameras > 20


def test_bad_step_input_is_a_clear_error() -> None:
    sim = simulator("lab3")
    period = sim.body.period_kernel(
        [10, 0.005, 0.05, 1.0, 25, 0.4, 1.0, 1.0, 0.9, 0.95, 400.0, 1000.0, 5]
    )
    with pytest.raises(ValueError, match="set_sensing, set_random and set_frames come first"):
        period.step_frame(MotorCommand(90, 90, 1, 1))
    optics = _kernels.Optics(sim.reflectance.optics_params())
    boxes = rays.boxes_of(sim.body.space).compiled
    sensing = sim.magnetometer.sensing_args()
    with pytest.raises(ValueError, match="set_reading must come first"):
        period.set_sensing(1, optics, boxes, *sensing)
    with pytest.raises(TypeError, match="optics must be an Optics"):
        period.set_sensing(1, boxes, boxes, *sensing)
    period.set_sensing(1, sim.reflectance.steady_on_optics(sim.body.space), boxes, *sensing)
    period.set_random(sim.rng.bit_generator)
    with pytest.raises(ValueError, match="set_frames come first"):
        period.step_frame(MotorCommand(90, 90, 1, 1))
    with pytest.raises(TypeError, match="set_frames"):
        period.set_frames(SensorFrame, FRAME_FIELDS)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="pose_type a tuple subclass"):
        period.set_frames(SensorFrame, FRAME_FIELDS, SensorFrame, 10.0, 0.0)
    with pytest.raises(TypeError, match="frame_names a tuple of its 6 fields"):
        period.set_frames(SensorFrame, FRAME_FIELDS[:3], Pose, 10.0, 0.0)
    with pytest.raises(ValueError, match=r"camera_rate_hz 0\.0 must be positive"):
        period.set_frames(SensorFrame, FRAME_FIELDS, Pose, 0.0, 0.0)
    with pytest.raises(AttributeError, match="duty_left"):
        sim._period.step_frame("forward")  # type: ignore[union-attr]


@pytest.mark.parametrize(
    "cmd",
    [
        MotorCommand(256, 0, 1, 1),
        MotorCommand(0, -1, 1, 1),
        MotorCommand(0, 0, 2, 1),
        MotorCommand(0, 0, 1, -3),
        MotorCommand(90, 90, 1, 1, stop_left_at=-2),
        MotorCommand(90, 90, 1, 1, stop_sum_at=-7),
        MotorCommand(2**70, 0, 1, 1),
        MotorCommand(0, 0, -(2**70), 1),
        MotorCommand(90, 90, 1, 1, stop_right_at=-(2**70)),
        MotorCommand(np.int64(300), 0, 1, 1),  # type: ignore[arg-type]
        MotorCommand(0, 0, 1, np.uint8(2)),  # type: ignore[arg-type]
        MotorCommand(90, 90, 1, 1, stop_sum_at=np.int32(-5)),  # type: ignore[arg-type]
    ],
)
def test_the_compiled_step_refuses_a_command_as_check_command_does(cmd: MotorCommand) -> None:
    """The compiled step checks the command in C: the same error, word for word, as
    ``check_command`` (the Python step's), and nothing drawn from the run's generator."""
    sim = simulator("lab3")
    assert sim._compiled_step
    with pytest.raises(ValueError) as expected:
        check_command(cmd)
    before = sim.rng.bit_generator.state
    with pytest.raises(ValueError) as got:
        sim.step_control(cmd)
    assert str(got.value) == str(expected.value)
    assert sim.rng.bit_generator.state == before


def test_the_compiled_step_takes_a_command_of_numpy_integers() -> None:
    """A command whose fields are numpy integers (a controller's arithmetic) steps as the
    same command of ints does."""
    plain, numpy_ints = simulator("lab3"), simulator("lab3")
    for i in range(30):
        cmd = MotorCommand(90 + i, 80, 1, i % 2, stop_sum_at=400)
        as_numpy = MotorCommand(*(np.int64(v) for v in dataclasses.astuple(cmd)))
        assert plain.step_control(cmd) == numpy_ints.step_control(as_numpy), i
    assert plain.truth() == numpy_ints.truth()


def test_the_period_holds_the_simulator_s_state() -> None:
    """The Period made at reset holds the state its step_frame steps (the Simulator reads and
    sets it there); before reset the state is at rest and stepping is refused."""
    cfg = compose_run(["maze=lab3"])
    maze = load_maze(cfg.maze, Path("."), cfg.camera)
    sim = Simulator(maze, cfg, np.random.default_rng(0))
    assert sim._state == (0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0)
    assert (sim.t_s, sim._polls_resume_s, sim._camera_frames) == (0.0, 0.0, 0)
    with pytest.raises(RuntimeError, match="reset"):
        sim.step_control(MotorCommand(90, 90, 1, 1))
    with pytest.raises(RuntimeError, match="reset"):
        sim._step_index = 3
    sim.reset(maze.start or (0, 0), Heading.N)
    period = sim._period
    assert period is not None
    assert sim._camera_frames == 1  # the frame at t = 0
    frame = sim.step_control(MotorCommand(120, 120, 1, 1))
    assert period.step_index == sim.substeps and frame.t_s == sim.t_s
    assert (frame.enc_left, frame.enc_right) == (period.state[5], period.state[7])
    assert period.resume_s > frame.t_s  # the reads took their time
    period.state = (0.1, 0.2, 0.3, 0.4, 1, 5, 0, 6)
    assert sim._motor.left_mps == 0.1 and sim._encoders[1].count == 6
    with pytest.raises(ValueError, match="state must hold 8 numbers"):
        period.state = (0.0, 1.0)
    with pytest.raises(TypeError, match="cannot be deleted"):
        del period.state
    with pytest.raises(TypeError, match="can't delete"):
        del period.step_index
    with pytest.raises(TypeError):
        period.resume_s = "soon"  # type: ignore[assignment]


@given(
    t_s=st.floats(allow_nan=False),
    td=st.tuples(*[st.integers(0, 3000)] * 4),
    mag=st.tuples(*[st.floats(allow_nan=False)] * 3),
    counts=st.tuples(st.integers(0, 2**40), st.integers(0, 2**40)),
    off=st.none() | st.tuples(*[st.integers(0, 3000)] * 4),
)
def test_new_frozen_makes_the_frame_the_dataclass_makes(
    t_s: float,
    td: tuple[int, int, int, int],
    mag: tuple[float, float, float],
    counts: tuple[int, int],
    off: tuple[int, int, int, int] | None,
) -> None:
    """The compiled step's frames (``_kernels.new_frozen``) are ``SensorFrame``'s own: equal,
    field for field, with the same hash and repr, and as frozen."""
    made = _kernels.new_frozen(SensorFrame, FRAME_FIELDS, t_s, td, mag, *counts, off)
    frame = SensorFrame(t_s, td, mag, *counts, off)
    assert type(made) is SensorFrame
    assert made == frame and hash(made) == hash(frame) and repr(made) == repr(frame)
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.t_s = 0.0  # type: ignore[misc]


def test_new_frozen_refuses_a_field_count_that_is_not_the_values() -> None:
    with pytest.raises(TypeError, match="as many field names as values"):
        _kernels.new_frozen(SensorFrame, FRAME_FIELDS, 0.0)
    with pytest.raises(AttributeError):
        _kernels.new_frozen(SensorFrame, ("t_s", "speed"), 0.0, 1.0)
