"""The reflective sensors read the way the paper says (sections 3.1, 6.2, Table 3)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from calibration_scripts import load

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim import rays
from mazebot_lab.sim.lighting import ambient_td_us, in_wall_shadow
from mazebot_lab.sim.reflectance import ReflectanceArray
from mazebot_lab.sim.world import PARTITION, POST, build_space

FL, FR, SL, SR = 0, 1, 2, 3
WEST_FACE_M = CELL_M + PARTITION_THICKNESS_M / 2  # cell (1, 1)'s west partition, east face


table3 = load("table3")


@pytest.fixture(scope="module")
def standard() -> RunConfig:
    cfg: RunConfig = table3.compose(["lighting=standard"])
    return cfg


def side_x_m(cfg: RunConfig) -> float:
    """How far ahead of the body centre the side sensors sit (robot config)."""
    return next(m.x_m for m in cfg.robot.sensors if m.name == "side_left")


def readings(cfg: RunConfig, maze: Maze, pose: Pose, n: int = 40, seed: int = 0) -> np.ndarray:
    """n readings (n, 4) at one pose, a new robot (sensor gains) each time."""
    rng = np.random.default_rng(seed)
    space = build_space(maze)
    out = []
    for k in range(n):
        sensors = ReflectanceArray(cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng)
        out.append(sensors.read(space, pose, 0.05 * k, rng).td_us)
    return np.array(out)


def left_gap_pose(gap_m: float, cfg: RunConfig) -> Pose:
    """Facing north in cell (1, 1), the side sensors at the middle of the side partitions."""
    half = cfg.robot.body_width_m / 2
    return Pose(WEST_FACE_M + gap_m + half, 1.5 * CELL_M - side_x_m(cfg), math.pi / 2)


def test_the_world_has_every_partition_and_post_as_a_static_box() -> None:
    maze = table3.side_maze(True, False)
    space = build_space(maze)
    shapes = list(space.static_body.shapes)
    posts = [s for s in shapes if s.collision_type == POST]
    partitions = [s for s in shapes if s.collision_type == PARTITION]
    assert len(posts) == len(maze.posts_m()) == 16
    assert len(partitions) == sum(b.wall for b in maze.borders())
    widths = sorted({round(s.bb.right - s.bb.left, 4) for s in partitions})
    assert widths == [PARTITION_THICKNESS_M, round(CELL_M - POST_M, 4)]


def test_a_partition_5_cm_away_reads_about_76_us(standard: RunConfig) -> None:
    td = readings(standard, table3.side_maze(True, True), left_gap_pose(0.05, standard))
    assert np.median(td[:, SL]) == pytest.approx(76, abs=6)


def test_a_robot_1_cm_from_the_left_partition_reads_tdL_in_0_38(standard: RunConfig) -> None:
    td = readings(standard, table3.side_maze(True, True), left_gap_pose(0.01, standard))
    assert np.all(td[:, SL] <= 38)
    assert np.all((td[:, SR] >= 81) & (td[:, SR] <= 140))  # the far side, 6.8 cm


def test_td_is_about_linear_in_distance_from_2_to_30_cm(standard: RunConfig) -> None:
    # The paper's calibration: a partition square to the beam, nothing else in the cone
    # (facing north, front_left, 30 mm left of the centre, faces the middle of a partition).
    maze = Maze.empty(7, 3)
    north_face = 3 * CELL_M - PARTITION_THICKNESS_M / 2
    distances_cm = np.array([2.0, 8.0, 16.0, 24.0, 30.0])
    medians = []
    for d in distances_cm:
        pose = Pose(3.5 * CELL_M + 0.030, north_face - d / 100 - 0.030, math.pi / 2)
        medians.append(np.median(readings(standard, maze, pose)[:, FL]))
    slope, intercept = np.polyfit(distances_cm, medians, 1)
    assert slope == pytest.approx(standard.sensors.reflectance.partition_slope_us_per_cm, rel=0.05)
    assert np.max(np.abs(np.polyval([slope, intercept], distances_cm) - medians)) < 10
    beyond = np.median(readings(standard, maze, pose._replace(y_m=north_face - 0.40))[:, FL])
    assert beyond > medians[-1] + 60  # steeper beyond 32 cm


def test_a_post_reads_near_zero_with_no_usable_distance_dependence(standard: RunConfig) -> None:
    maze = table3.side_maze(True, True)
    for gap_cm in (0.5, 2.0, 4.0, 7.0):
        half = standard.robot.body_width_m / 2
        # the side sensors exactly abreast of the border's posts
        pose = Pose(WEST_FACE_M + gap_cm / 100 + half, 2 * CELL_M - side_x_m(standard), math.pi / 2)
        td = readings(standard, maze, pose)[:, SL]
        assert np.mean(td <= 38) >= 0.95, (gap_cm, td)


def test_an_absent_side_partition_reads_at_least_151(standard: RunConfig) -> None:
    td = readings(standard, table3.side_maze(False, False), left_gap_pose(0.039, standard))
    assert np.all(td[:, SL] >= 151) and np.all(td[:, SR] >= 141)


def test_at_a_cell_centre_facing_a_partition_the_front_sensors_do_not_stop(
    standard: RunConfig,
) -> None:
    td = readings(standard, Maze.empty(1, 1), Pose(0.5 * CELL_M, 0.5 * CELL_M, math.pi / 2))
    assert np.all(td[:, [FL, FR]] > standard.controller.front_stop_us)


def test_far_posts_across_a_corridor_do_not_stop_the_robot(standard: RunConfig) -> None:
    maze = Maze.empty(1, 4)
    for lateral_m in (-0.02, 0.0, 0.02):
        for y_cells in (0.5, 1.0, 1.5, 2.0):
            pose = Pose(0.5 * CELL_M + lateral_m, y_cells * CELL_M, math.pi / 2)
            td = readings(standard, maze, pose, n=20)
            assert np.all(td[:, [FL, FR]] > 60), (lateral_m, y_cells)


def test_under_sunlight_an_open_space_front_sensor_reads_below_60_us() -> None:
    sunlight = table3.compose(["lighting=sunlight"])
    window = sunlight.lighting.window_azimuth_rad
    centre = 3.5 * CELL_M
    toward = readings(sunlight, Maze.empty(7, 7), Pose(centre, centre, window))
    away = readings(sunlight, Maze.empty(7, 7), Pose(centre, centre, window + math.pi))
    # The robot stops on either front sensor: in every reading one of them is below 60 us.
    assert np.all(toward[:, [FL, FR]].min(axis=1) < 60)
    assert np.median(toward[:, [FL, FR]]) < 45
    assert np.all(away[:, [FL, FR]] > 60)


def test_a_wall_between_a_sensor_and_the_window_shadows_it() -> None:
    lighting = table3.compose(["lighting=sunlight"]).lighting  # light from the east
    space = build_space(Maze.empty(1, 1))
    near_east_wall = (CELL_M - 0.03, 0.5 * CELL_M)
    assert in_wall_shadow(space, near_east_wall, 0.02, lighting)
    # 15 cm of open floor toward the window: beyond the 14 cm shadow
    open_space = build_space(Maze.empty(3, 1))
    assert not in_wall_shadow(open_space, (CELL_M + 0.03, 0.5 * CELL_M), 0.02, lighting)
    shadowed = ambient_td_us(lighting, near_east_wall, 0.0, 0.0, space, 1.0)
    assert shadowed == pytest.approx(lighting.ambient_td_us)


def test_on_and_off_restores_sunlight_readings_within_15_percent_of_dark() -> None:
    maze = table3.side_maze(True, True)
    dark = table3.compose(["lighting=dark"])
    pose = left_gap_pose(0.039, dark)
    dark_td = np.median(readings(dark, maze, pose)[:, [SL, SR]])
    sun_on = table3.compose(["lighting=sunlight"])
    sun_on_td = np.median(readings(sun_on, maze, pose)[:, [SL, SR]])
    sun_comp = table3.compose(["lighting=sunlight", "sensors.reflectance.mode=on_and_off"])
    comp = readings(sun_comp, maze, pose)[:, [SL, SR]]
    assert sun_on_td < 0.8 * dark_td  # sunlight's infrared shortens every reading
    assert np.median(comp) == pytest.approx(dark_td, rel=0.15)


def test_on_and_off_reports_the_emitters_off_reading() -> None:
    cfg = table3.compose(["lighting=sunlight", "sensors.reflectance.mode=on_and_off"])
    rng = np.random.default_rng(0)
    sensors = ReflectanceArray(cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng)
    reading = sensors.read(build_space(Maze.empty(2, 2)), Pose(0.2, 0.2, 0.0), 0.0, rng)
    assert reading.off_td_us is not None and len(reading.off_td_us) == 4
    assert all(0 <= v <= 2000 for v in reading.off_td_us + reading.td_us)


def test_dark_and_standard_read_the_emitter_only_characteristic(standard: RunConfig) -> None:
    dark = table3.compose(["lighting=dark"])
    maze = table3.side_maze(True, True)
    pose = left_gap_pose(0.03, dark)
    assert np.median(readings(dark, maze, pose)[:, SL]) == pytest.approx(
        np.median(readings(standard, maze, pose)[:, SL]), abs=2
    )


def test_office_light_flickers_at_100_hz() -> None:
    office = table3.compose(["lighting=office"]).lighting
    space = build_space(Maze.empty(1, 1))
    td = [ambient_td_us(office, (0.09, 0.09), 0.0, t, space, 1.0) for t in (0.0, 0.005, 0.01)]
    assert td[0] < td[1]  # half a period later the lamps are dimmer
    assert td[0] == pytest.approx(td[2])


def test_readings_are_quantised_to_4_us_and_clipped_to_the_timeout(standard: RunConfig) -> None:
    td = readings(standard, Maze.empty(7, 7), Pose(3.5 * CELL_M, 3.5 * CELL_M, 0.0))
    assert np.all(td % 4 == 0)
    assert np.all(td <= 2000)
    # Nothing at all within a 15 cm range ahead (the nearest posts ahead are farther): the
    # light never comes back and the read gives up at exactly the timeout.
    short = dataclasses.replace(
        standard,
        sensors=dataclasses.replace(
            standard.sensors,
            reflectance=dataclasses.replace(standard.sensors.reflectance, max_range_m=0.15),
        ),
    )
    front = readings(short, Maze.empty(7, 7), Pose(3.5 * CELL_M, 3.5 * CELL_M, 0.0))[:, [FL, FR]]
    assert np.all(front == 2000)


def test_the_same_seed_gives_the_same_readings(standard: RunConfig) -> None:
    maze = table3.side_maze(True, False)
    pose = left_gap_pose(0.02, standard)
    assert np.array_equal(
        readings(standard, maze, pose, seed=3), readings(standard, maze, pose, seed=3)
    )


def test_a_ray_meeting_nothing_within_range_has_no_material() -> None:
    space = build_space(Maze.empty(3, 3))
    hit = rays.cast(space, (0.276, 0.276), 0.0, 0.05, 0.1, 3)
    assert hit.material is None and math.isinf(hit.distance_m)
    hit = rays.cast(space, (0.276, 0.276), 0.0, 0.40, 0.0, 1)
    assert hit.material == PARTITION
    assert hit.distance_m == pytest.approx(3 * CELL_M - PARTITION_THICKNESS_M / 2 - 0.276)
    assert hit.incidence_rad == pytest.approx(0.0)
