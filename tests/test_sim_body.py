"""The robot's body in pymunk: driven through force-limited joints, stopped by walls."""

from __future__ import annotations

import dataclasses
import math

import pytest
from composed import compose_run

from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, Pose, cell_centre_m
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.text_format import parse_text
from mazebot_lab.sim.body import CONTACT_SLOP_M, RobotBody
from mazebot_lab.sim.world import build_space

ROBOT = compose_run().robot  # conf/robot/paper.yaml's
DT_S = 0.002

# 3 x 3 cells, a partition north of the middle cell.
BOXED = parse_text(
    "o---o---o---o\n"
    "|           |\n"
    "o   o---o   o\n"
    "|           |\n"
    "o   o   o   o\n"
    "|           |\n"
    "o---o---o---o\n"
)


def robot_in(maze: Maze, cell: tuple[int, int], theta_rad: float) -> RobotBody:
    robot = RobotBody(build_space(maze), ROBOT)
    robot.place(Pose(*cell_centre_m(cell), theta_rad))
    return robot


def drive(
    robot: RobotBody, v_left_mps: float, v_right_mps: float, seconds: float
) -> tuple[list[float], list[float]]:
    steps = round(seconds / DT_S)
    return robot.drive([v_left_mps] * steps, [v_right_mps] * steps, DT_S)


def test_on_open_floor_the_body_moves_at_the_wheels_speed() -> None:
    robot = robot_in(Maze.empty(3, 3), (1, 0), math.pi / 2)
    drive(robot, 0.1, 0.1, 0.2)  # settle
    y0_m = robot.pose().y_m
    drive(robot, 0.1, 0.1, 1.0)
    assert robot.pose().y_m - y0_m == pytest.approx(0.1, rel=0.02)
    assert robot.pose().x_m == pytest.approx(cell_centre_m((1, 0))[0], abs=1e-4)
    assert robot.collisions == []


def test_the_wheels_opposite_turn_the_body_on_the_spot() -> None:
    robot = robot_in(Maze.empty(3, 3), (1, 1), 0.0)
    # 0.1 m/s each way on a 9 cm track: 2.22 rad/s, a quarter turn in 0.707 s
    drive(robot, -0.1, 0.1, math.pi / 2 / (0.2 / 0.090))
    pose = robot.pose()
    assert pose.theta_rad == pytest.approx(math.pi / 2, abs=0.05)
    assert math.dist((pose.x_m, pose.y_m), cell_centre_m((1, 1))) < 1e-3


def test_each_wheels_ground_speed_comes_from_the_body_motion() -> None:
    robot = robot_in(Maze.empty(3, 3), (1, 1), 0.0)
    drive(robot, 0.05, 0.15, 0.3)
    (left_mps,), (right_mps,) = drive(robot, 0.05, 0.15, DT_S)
    assert left_mps == pytest.approx(0.05, rel=0.02)
    assert right_mps == pytest.approx(0.15, rel=0.02)


def test_driving_into_a_partition_is_stopped_by_it_and_counted_as_a_collision() -> None:
    robot = robot_in(BOXED, (1, 1), math.pi / 2)
    wall_face_m = 2 * CELL_M - PARTITION_THICKNESS_M / 2
    front_m = ROBOT.body_length_m / 2
    for _ in range(round(3.0 / DT_S)):  # full speed for 3 s: 1.2 m of wheel travel
        (left_mps,), (right_mps,) = drive(robot, 0.4, 0.4, DT_S)
        # never through the wall: at most one step's travel of overlap, pushed back out
        assert robot.pose().y_m + front_m < wall_face_m + 0.4 * DT_S + CONTACT_SLOP_M
    assert robot.pose().y_m + front_m == pytest.approx(wall_face_m, abs=0.0005)
    assert abs(left_mps) < 0.01 and abs(right_mps) < 0.01  # the wheels slip, the body stays
    assert len(robot.collisions) == 1
    hit = robot.collisions[0]
    assert hit.hit == "partition"
    assert hit.y_m == pytest.approx(wall_face_m, abs=0.002)
    # from rest, the tyres' traction accelerates the body at max_force / mass up to 0.4 m/s
    gap_m = wall_face_m - front_m - 1.5 * CELL_M
    assert hit.t_s == pytest.approx(
        gap_m / 0.4 + 0.4 / (2 * ROBOT.max_force_n / ROBOT.mass_kg), abs=0.005
    )


def test_a_post_is_a_collision_too() -> None:
    # Facing north-east from the middle cell of an empty maze: the corner post at (2, 2).
    robot = robot_in(Maze.empty(3, 3), (1, 1), math.pi / 4)
    drive(robot, 0.3, 0.3, 1.0)
    assert [c.hit for c in robot.collisions][:1] == ["post"]
    first = robot.collisions[0]
    assert math.dist((first.x_m, first.y_m), (2 * CELL_M, 2 * CELL_M)) < POST_M


def test_a_robot_without_a_track_is_refused_by_value() -> None:
    with pytest.raises(ConfigError, match=r"robot\.wheel_track_m 0\.0"):
        RobotBody(build_space(Maze.empty(1, 1)), dataclasses.replace(ROBOT, wheel_track_m=0.0))
