"""The simulated world stepped by the control loop, checked against the paper's numbers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hydra import compose, initialize_config_module
from test_sim_body import BOXED  # 3 x 3 cells, a partition north of the middle cell

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, Heading, cell_centre_m
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import STOP, MotorCommand, SensorFrame
from mazebot_lab.sim.body import CONTACT_SLOP_M
from mazebot_lab.sim.simulator import Simulator

OPEN = Maze.empty(3, 3)
MIDDLE = (1, 1)


@pytest.fixture(scope="module")
def cfg() -> RunConfig:
    """The shipped paper profiles (robot, sensors, controller, backend)."""
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=["maze=file", "maze.path=x.txt"]))


def sim_in(maze: Maze, cfg: RunConfig, seed: int = 0, heading: Heading = Heading.N) -> Simulator:
    sim = Simulator(maze, cfg, np.random.default_rng(seed))
    sim.reset(MIDDLE, heading)
    return sim


def pulses_then_stop(sim: Simulator, duty: int, dirs: tuple[int, int], pulses: int) -> SensorFrame:
    """Drive each wheel until its encoder counted ``pulses`` (the executive's spot turn), then
    wait for the robot to stop; returns the last frame."""
    frame = sim.step_control(STOP)
    start = (frame.enc_left, frame.enc_right)
    for _ in range(100):
        left = 0 if frame.enc_left - start[0] >= pulses else duty
        right = 0 if frame.enc_right - start[1] >= pulses else duty
        frame = sim.step_control(MotorCommand(left, right, *dirs))
    return frame


def turned_deg(sim: Simulator, before_rad: float) -> float:
    return math.degrees(math.remainder(sim.truth().theta_rad - before_rad, math.tau))


@pytest.mark.parametrize("seed", range(4))
def test_a_spot_turn_at_d90_for_6_pulses_a_wheel_turns_the_robot_about_90_degrees(
    cfg: RunConfig, seed: int
) -> None:
    sim = sim_in(OPEN, cfg, seed)
    before = sim.truth()
    pulses_then_stop(sim, 90, (0, 1), 6)  # Table 2, action 1 (turn left)
    assert turned_deg(sim, before.theta_rad) == pytest.approx(90, abs=15)
    assert math.dist(sim.truth()[:2], before[:2]) < 0.01  # on the spot
    before = sim.truth()
    pulses_then_stop(sim, 90, (1, 0), 6)  # action 2 (turn right)
    assert turned_deg(sim, before.theta_rad) == pytest.approx(-90, abs=15)


@pytest.mark.parametrize("seed", range(4))
def test_13_pulses_turn_it_about_180_degrees(cfg: RunConfig, seed: int) -> None:
    sim = sim_in(OPEN, cfg, seed)
    before = sim.truth().theta_rad
    pulses_then_stop(sim, 90, (0, 1), 13)  # Table 2, action 3 (turn back)
    assert abs(turned_deg(sim, before)) == pytest.approx(180, abs=15)


@pytest.mark.parametrize("seed", range(4))
def test_15_pulses_straight_are_about_15_cm(cfg: RunConfig, seed: int) -> None:
    sim = sim_in(OPEN, cfg, seed)
    y0_m = sim.truth().y_m
    pulses_then_stop(sim, 90, (1, 1), 15)  # the entrance to the adjacent cell
    assert sim.truth().y_m - y0_m == pytest.approx(0.15, abs=0.02)


def test_d90_drives_between_10_and_15_cm_per_second(cfg: RunConfig) -> None:
    sim = sim_in(OPEN, cfg)
    for _ in range(10):
        sim.step_control(MotorCommand(90, 90, 1, 1))
    y0_m = sim.truth().y_m
    for _ in range(4):
        sim.step_control(MotorCommand(90, 90, 1, 1))
    assert 0.10 <= (sim.truth().y_m - y0_m) / 0.2 <= 0.15


def test_d_below_the_dead_zone_does_not_move_the_robot(cfg: RunConfig) -> None:
    sim = sim_in(OPEN, cfg)
    before = sim.truth()
    dead = cfg.robot.motors.dead_zone_duty
    for _ in range(40):
        frame = sim.step_control(MotorCommand(dead, dead - 5, 1, 0))
    assert math.dist(sim.truth()[:2], before[:2]) < 1e-9
    assert (frame.enc_left, frame.enc_right) == (0, 0)


def test_after_d0_the_robot_coasts_to_a_stop(cfg: RunConfig) -> None:
    sim = sim_in(OPEN, cfg)
    for _ in range(20):
        sim.step_control(MotorCommand(90, 90, 1, 1))
    y_stop_m = sim.truth().y_m
    for _ in range(20):
        sim.step_control(STOP)
    coast_m = sim.truth().y_m - y_stop_m
    assert 0.005 < coast_m < 0.02  # about speed x coasting time constant
    y_m = sim.truth().y_m
    sim.step_control(STOP)
    assert sim.truth().y_m - y_m < 1e-5


def test_driving_into_a_partition_is_stopped_by_it_and_counted_as_a_collision(
    cfg: RunConfig,
) -> None:
    sim = sim_in(BOXED, cfg)
    wall_face_m = 2 * CELL_M - PARTITION_THICKNESS_M / 2
    front_m = cfg.robot.body_length_m / 2
    one_step_m = cfg.robot.motors.max_wheel_speed_mps / cfg.backend.physics_rate_hz
    for _ in range(60):  # full speed for 3 s
        frame = sim.step_control(MotorCommand(255, 255, 1, 1))
        assert sim.truth().y_m + front_m < wall_face_m + one_step_m + CONTACT_SLOP_M
    assert [c.hit for c in sim.collisions] == ["partition"]
    # Blocked, the wheels spin on the floor and their discs go on counting: 1 s at full
    # speed is 40 cm of rim travel, about 40 pulses, while the body stands at the wall.
    y_m = sim.truth().y_m
    for _ in range(20):
        held = sim.step_control(MotorCommand(255, 255, 1, 1))
    assert sim.truth().y_m == pytest.approx(y_m, abs=0.002)
    rim_pulses = cfg.robot.motors.max_wheel_speed_mps / sim.pulse_m
    assert held.enc_left - frame.enc_left == pytest.approx(rim_pulses, abs=2)
    assert held.enc_right - frame.enc_right == pytest.approx(rim_pulses, abs=2)


def test_a_slipping_wheel_counts_more_than_the_ground_it_covers(cfg: RunConfig) -> None:
    def drive_2_s(slip: float) -> tuple[float, int]:
        slipping = dataclasses.replace(
            cfg,
            sensors=dataclasses.replace(
                cfg.sensors, encoders=dataclasses.replace(cfg.sensors.encoders, slip=slip)
            ),
        )
        sim = sim_in(Maze.empty(3, 3), slipping)
        sim.reset((1, 0), Heading.N)
        y0_m = sim.truth().y_m
        for _ in range(40):
            frame = sim.step_control(MotorCommand(90, 90, 1, 1))
        return sim.truth().y_m - y0_m, frame.enc_left + frame.enc_right

    dry_m, dry_pulses = drive_2_s(0.0)
    wet_m, wet_pulses = drive_2_s(0.2)
    assert wet_m == pytest.approx(0.8 * dry_m, rel=0.03)  # the body covers 80 % ...
    assert abs(wet_pulses - dry_pulses) <= 2  # ... of the same count


def scripted(i: int) -> MotorCommand:
    """A command sequence that drives, turns, stops and reverses."""
    return (
        MotorCommand(90, 90, 1, 1),
        MotorCommand(120, 50, 1, 1),
        MotorCommand(90, 90, 0, 1),
        STOP,
        MotorCommand(50, 120, 0, 0),
    )[(i // 15) % 5]


def run_scripted(cfg: RunConfig, seed: int) -> list[object]:
    sim = sim_in(OPEN, cfg, seed)
    trace: list[object] = []
    for i in range(200):
        trace += [sim.step_control(scripted(i)), sim.truth(), sim.camera()]
    return [*trace, list(sim.collisions)]


def test_the_same_seed_gives_bit_identical_frames(cfg: RunConfig) -> None:
    first = run_scripted(cfg, 7)
    assert first == run_scripted(cfg, 7)
    assert first != run_scripted(cfg, 8)


def test_reset_places_the_robot_at_the_cell_centre_facing_the_heading(cfg: RunConfig) -> None:
    sim = Simulator(OPEN, cfg, np.random.default_rng(0))
    frame = sim.reset((2, 0), Heading.W)
    assert frame.t_s == 0.0 and (frame.enc_left, frame.enc_right) == (0, 0)
    assert sim.truth() == pytest.approx((*cell_centre_m((2, 0)), math.pi))
    reading = sim.camera()
    assert reading is not None and reading.cell == (2, 0)


def test_the_camera_sends_a_frame_at_its_rate(cfg: RunConfig) -> None:
    sim = sim_in(OPEN, cfg)
    sim.camera()
    got = [sim.camera() is not None for _ in range(20) if sim.step_control(STOP)]
    per_second = cfg.sensors.camera.rate_hz
    assert sum(got) == round(20 / cfg.controller.loop_rate_hz * per_second)


def test_each_control_step_is_one_loop_period(cfg: RunConfig) -> None:
    sim = sim_in(OPEN, cfg)
    frames = [sim.step_control(STOP) for _ in range(3)]
    assert [f.t_s for f in frames] == pytest.approx([0.05, 0.10, 0.15])
    assert all(isinstance(td, int) for td in frames[0].td_us)


def test_a_physics_rate_that_does_not_divide_into_control_periods_is_refused(
    cfg: RunConfig,
) -> None:
    bad = dataclasses.replace(cfg, backend=dataclasses.replace(cfg.backend, physics_rate_hz=250))
    with pytest.raises(ConfigError, match="physics_rate_hz 250"):
        Simulator(OPEN, bad, np.random.default_rng(0))


def test_on_and_off_mode_adds_the_emitters_off_reading_to_the_frame(cfg: RunConfig) -> None:
    on_and_off = dataclasses.replace(
        cfg,
        sensors=dataclasses.replace(
            cfg.sensors, reflectance=dataclasses.replace(cfg.sensors.reflectance, mode="on_and_off")
        ),
    )
    frame = sim_in(OPEN, on_and_off).step_control(STOP)
    assert frame.td_off_us is not None and all(isinstance(td, int) for td in frame.td_off_us)
    assert sim_in(OPEN, cfg).step_control(STOP).td_off_us is None


def test_a_long_sensor_read_delays_a_pulse_limit_by_its_length_only(cfg: RunConfig) -> None:
    # The main loop polls no encoder while it reads the sensors; an edge then counts when
    # the read ends. A 20 ms read delays a 6-pulse cut by at most 20 ms (2.3 mm at D 90).
    def rim_pulses_after_limit(read_time_us: float) -> float:
        slow = dataclasses.replace(
            cfg,
            sensors=dataclasses.replace(
                cfg.sensors,
                magnetometer=dataclasses.replace(
                    cfg.sensors.magnetometer, read_time_us=read_time_us
                ),
            ),
        )
        travelled = []
        for seed in range(8):
            sim = sim_in(OPEN, slow, seed)
            frame = sim.step_control(STOP)
            start_m = sim._travel_m[0]
            limited = MotorCommand(
                90, 90, 1, 1, stop_left_at=frame.enc_left + 6, stop_right_at=frame.enc_right + 6
            )
            for _ in range(30):
                sim.step_control(limited)
            travelled.append((sim._travel_m[0] - start_m) / sim.pulse_m)
        return float(np.mean(travelled))

    quick, slow_read = rim_pulses_after_limit(0.0), rim_pulses_after_limit(20000.0)
    pulse_m = math.pi * cfg.robot.wheel_diameter_m / cfg.robot.encoder_counts_per_rev
    assert 0.0 <= slow_read - quick < 0.02 * 0.113 / pulse_m + 0.1
