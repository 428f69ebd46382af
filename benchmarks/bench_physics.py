"""Physics speed: the bare pymunk floor against the simulator with its sensors (DESIGN 6).

Both drive the robot in lab3's walls with one scripted command sequence (drive, turn,
stop, reverse), measured side by side in one process:
- floor: the same pymunk steps and nothing else (no motor model, encoders, sensors or
  recording), as ``RobotBody.drive`` steps them (in C, through pymunk's Chipmunk), the
  control body following the wheels each step at the rim speeds the simulator's motor
  model gives them (computed before the clock starts): the simulator's own path, its
  collisions included (the two end in the same pose, checked). Beside it, for the record:
  the same steps in Python through pymunk's API (``drive_reference``: the floor as it was
  measured before the loop was compiled); the floor as it was measured until 2026-12-23,
  each command's steady speed from its first step (another path than the simulator's,
  with other collisions and its speeds worked out in the timed loop); and ``space.step``
  alone, the control body set once a period;
- simulator: ``Simulator.step_control``, with the reflective sensors and the
  magnetometer read once a control period and the camera at its rate.
Target: the simulator at most 2x the floor and at least 300x real time.

Prints the figures and writes them to benchmarks/results/physics.json.
Usage: python benchmarks/bench_physics.py [--seconds 20] [--repeats 5] [--rates 200 400 500 1000]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose, initialize_config_module

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.geometry import Heading, Pose, cell_centre_m
from mazebot_lab.maze.load import load_maze
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import STOP, MotorCommand
from mazebot_lab.sim.body import RobotBody
from mazebot_lab.sim.motors import MotorState, motor_steps, target_speed_mps
from mazebot_lab.sim.simulator import Simulator
from mazebot_lab.sim.world import build_space

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "physics.json"
SCRIPT = (
    MotorCommand(90, 90, 1, 1),
    MotorCommand(120, 50, 1, 1),
    MotorCommand(90, 90, 0, 1),
    STOP,
    MotorCommand(50, 120, 0, 0),
)


def command(i: int) -> MotorCommand:
    return SCRIPT[(i // 15) % len(SCRIPT)]


def load_config() -> RunConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=["maze=lab3"]))


def start_of(maze: Maze) -> tuple[int, int]:
    return maze.start or (0, 0)


Speeds = list[tuple[list[float], list[float]]]


def wheel_speeds(cfg: RunConfig, periods: int) -> Speeds:
    """The rim speeds the simulator's motor model gives each physics step of the script, a
    list a period, as ``Simulator._advance`` hands them to ``RobotBody.drive`` (with the
    encoders' slip taken off): driven with these, the bare body follows the simulator's
    own path, collisions included."""
    substeps = round(cfg.backend.physics_rate_hz / cfg.controller.loop_rate_hz)
    dt_s = 1.0 / cfg.backend.physics_rate_hz
    share = 1.0 - cfg.sensors.encoders.slip
    state, speeds = MotorState(), []
    for i in range(periods):
        left, right = motor_steps(state, command(i), dt_s, substeps, cfg.robot.motors)
        state = MotorState(left[-1], right[-1])
        speeds.append(([v * share for v in left], [v * share for v in right]))
    return speeds


def floor(
    maze: Maze, cfg: RunConfig, periods: int, drive: str | None, speeds: Speeds | None = None
) -> tuple[float, Pose]:
    """Wall seconds for the bare pymunk steps of ``periods`` control periods, and the pose
    they end in.

    With ``drive`` ("drive": ``RobotBody.drive``, compiled; "drive_reference": the same in
    Python), the control body follows the wheels every step (the least the robot needs to
    move right): at ``speeds`` (``wheel_speeds``: the simulator's own path), or else at each
    command's steady speed (the floor as it was first measured: another path than the
    simulator's, with other collisions); with None, the control body is set once a period
    at the steady speeds and only ``space.step`` runs.
    """
    robot = RobotBody(build_space(maze), cfg.robot)
    robot.place(Pose(*cell_centre_m(start_of(maze)), Heading.N.theta_rad))
    space, control, body = robot.space, robot.control, robot.body
    substeps = round(cfg.backend.physics_rate_hz / cfg.controller.loop_rate_hz)
    dt_s = 1.0 / cfg.backend.physics_rate_hz
    motors = cfg.robot.motors
    begin = time.perf_counter()
    if drive is not None and speeds is not None:
        step = getattr(robot, drive)
        for left, right in speeds[:periods]:
            step(left, right, dt_s)
        return time.perf_counter() - begin, robot.pose()
    for i in range(periods):
        cmd = command(i)
        v_left = target_speed_mps(cmd.duty_left, cmd.dir_left, motors.left_gain, motors)
        v_right = target_speed_mps(cmd.duty_right, cmd.dir_right, motors.right_gain, motors)
        if drive is not None:
            getattr(robot, drive)([v_left] * substeps, [v_right] * substeps, dt_s)
            continue
        v_mps = (v_left + v_right) / 2
        control.velocity = (v_mps * math.cos(body.angle), v_mps * math.sin(body.angle))
        control.angular_velocity = (v_right - v_left) / cfg.robot.wheel_track_m
        for _ in range(substeps):
            space.step(dt_s)
    return time.perf_counter() - begin, robot.pose()


def simulator(maze: Maze, cfg: RunConfig, periods: int) -> tuple[float, int, Pose]:
    """Wall seconds for ``periods`` control steps of the simulator, its collisions and the
    pose it ends in."""
    sim = Simulator(maze, cfg, np.random.default_rng(0))
    sim.reset(start_of(maze), Heading.N)
    begin = time.perf_counter()
    for i in range(periods):
        sim.step_control(command(i))
        sim.camera()
    return time.perf_counter() - begin, len(sim.collisions), sim.truth()


def sensor_reads_us(
    maze: Maze, cfg: RunConfig, reads: int = 400, repeats: int = 5
) -> dict[str, float]:
    """Microseconds per reading of each sensor model, at the start pose (the least of
    ``repeats`` runs of ``reads`` readings each)."""
    sim = Simulator(maze, cfg, np.random.default_rng(0))
    sim.reset(start_of(maze), Heading.N)
    pose, space, rng = sim.truth(), sim.body.space, np.random.default_rng(1)
    reflectance_s = magnetometer_s = math.inf
    for _ in range(repeats):
        begin = time.perf_counter()
        for _ in range(reads):
            sim.reflectance.read(space, pose, 0.0, rng)
        middle = time.perf_counter()
        for _ in range(reads):
            sim.magnetometer.read(pose, rng)
        end = time.perf_counter()
        reflectance_s = min(reflectance_s, middle - begin)
        magnetometer_s = min(magnetometer_s, end - middle)
    return {
        "reflectance_read_us": 1e6 * reflectance_s / reads,
        "magnetometer_read_us": 1e6 * magnetometer_s / reads,
    }


def measure(maze: Maze, cfg: RunConfig, seconds: float, repeats: int) -> dict[str, Any]:
    periods = round(seconds * cfg.controller.loop_rate_hz)
    steps = periods * round(cfg.backend.physics_rate_hz / cfg.controller.loop_rate_hz)
    speeds = wheel_speeds(cfg, periods)
    # Interleaved, best of each: other work on the machine only ever slows a run down.
    step_only_s = floor_s = steady_s = python_s = sim_s = math.inf
    for _ in range(repeats):
        step_only_s = min(step_only_s, floor(maze, cfg, periods, None)[0])
        run_s, floor_pose = floor(maze, cfg, periods, "drive", speeds)
        floor_s = min(floor_s, run_s)
        steady_s = min(steady_s, floor(maze, cfg, periods, "drive")[0])
        python_s = min(python_s, floor(maze, cfg, periods, "drive_reference", speeds)[0])
        run_s, collisions, sim_pose = simulator(maze, cfg, periods)
        sim_s = min(sim_s, run_s)
    # the floor drove the simulator's path: the same pose at the end, to rounding
    pairs = zip(floor_pose, sim_pose, strict=True)
    same_path = all(math.isclose(a, b, abs_tol=1e-9) for a, b in pairs)
    return {
        "physics_rate_hz": cfg.backend.physics_rate_hz,
        "sim_seconds": seconds,
        "physics_steps": steps,
        "floor_follows_the_simulator_s_path": same_path,
        "space_step_only_steps_per_s": steps / step_only_s,
        "floor_steps_per_s": steps / floor_s,
        "simulator_steps_per_s": steps / sim_s,
        "ratio_simulator_to_floor": sim_s / floor_s,
        "ratio_simulator_to_floor_steady_speeds": sim_s / steady_s,
        "floor_python_steps_per_s": steps / python_s,
        "ratio_simulator_to_floor_python": sim_s / python_s,
        "floor_python_us_per_control_period": 1e6 * python_s / periods,
        "ratio_simulator_to_space_step_only": sim_s / step_only_s,
        "floor_real_time_factor": seconds / floor_s,
        "simulator_real_time_factor": seconds / sim_s,
        "simulator_us_per_control_period": 1e6 * sim_s / periods,
        "floor_us_per_control_period": 1e6 * floor_s / periods,
        "collisions": collisions,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=5, help="runs of each, the best counts")
    parser.add_argument("--rates", type=float, nargs="+", default=[200, 400, 500, 1000])
    args = parser.parse_args()
    cfg = load_config()
    maze = load_maze(cfg.maze, ROOT, cfg.camera)
    rows = []
    for rate_hz in args.rates:
        rated = dataclasses.replace(
            cfg, backend=dataclasses.replace(cfg.backend, physics_rate_hz=rate_hz)
        )
        row = measure(maze, rated, args.seconds, args.repeats)
        rows.append(row)
        print(
            f"{rate_hz:6.0f} Hz: space.step only {row['space_step_only_steps_per_s']:8.0f}, "
            f"floor {row['floor_steps_per_s']:8.0f} steps/s "
            f"({row['floor_real_time_factor']:5.0f}x real time); simulator "
            f"{row['simulator_steps_per_s']:8.0f} steps/s "
            f"({row['simulator_real_time_factor']:5.0f}x real time, "
            f"{row['simulator_us_per_control_period']:4.0f} us a period); "
            f"ratio to floor {row['ratio_simulator_to_floor']:.2f}; the floor stepped from "
            f"Python {row['floor_python_steps_per_s']:8.0f} steps/s "
            f"({row['floor_python_us_per_control_period']:4.0f} us a period), ratio to it "
            f"{row['ratio_simulator_to_floor_python']:.2f}; to the floor at each command's "
            f"steady speed (another path) {row['ratio_simulator_to_floor_steady_speeds']:.2f}; "
            f"the floor on the simulator's path: {row['floor_follows_the_simulator_s_path']}"
        )
    sensors = sensor_reads_us(maze, cfg)
    # A reading's cost beside the floor: what one control period of bare physics costs.
    floor_period_us = rows[0]["floor_us_per_control_period"]
    sensors["floor_us_per_control_period"] = floor_period_us
    sensors["reflectance_read_over_floor_period"] = round(
        sensors["reflectance_read_us"] / floor_period_us, 2
    )
    print(
        f"sensors once a control period: reflectance {sensors['reflectance_read_us']:.0f} us, "
        f"magnetometer {sensors['magnetometer_read_us']:.0f} us a reading; the floor "
        f"{floor_period_us:.0f} us a control period (reflectance "
        f"{sensors['reflectance_read_over_floor_period']}x that)"
    )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    results = {"maze": cfg.maze.name, "runs": rows, "sensors": sensors}
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
