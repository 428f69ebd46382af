"""The extractor on rendered frames with known ground truth, good and bad."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebot_lab.camera.extract import Extraction, ExtractionError, extract
from mazebot_lab.camera.render import KitRenderer
from mazebot_lab.camera.trials import random_maze, random_trial
from mazebot_lab.config.schema import OverheadCameraConfig, RobotConfig
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.text_format import parse_text

BODY = RobotConfig()
SIZE_M = (BODY.body_length_m, BODY.body_width_m, BODY.body_height_m)
LAB1 = parse_text(
    """
o---o---o---o---o
|             G |
o---o---o---o   o
|           |   |
o   o   o   o   o
|   |       |   |
o   o   o   o   o
| S |           |
o---o---o---o---o
""",
    "lab1",
)


def camera(tilt_deg: float = 7.0, turn_deg: float = -6.0) -> OverheadCameraConfig:
    cfg = OverheadCameraConfig()
    cfg.mount.tilt_rad = math.radians(tilt_deg)
    cfg.mount.tilt_azimuth_rad = 0.8
    cfg.mount.turn_rad = math.radians(turn_deg)
    return cfg


def seen(maze: Maze, cfg: OverheadCameraConfig, robot: Pose | None) -> Extraction:
    renderer = KitRenderer(maze, cfg, SIZE_M)
    image = renderer.render(robot, np.random.default_rng(0))
    return extract(image, renderer.intrinsics)


def assert_same_walls(found: Maze, truth: Maze) -> None:
    assert (found.width, found.height) == (truth.width, truth.height)
    assert np.array_equal(found.h_walls, truth.h_walls)
    assert np.array_equal(found.v_walls, truth.v_walls)


def assert_pose_near(found: Pose | None, truth: Pose) -> None:
    assert found is not None
    assert math.hypot(found.x_m - truth.x_m, found.y_m - truth.y_m) < 0.010
    assert abs(math.remainder(found.theta_rad - truth.theta_rad, math.tau)) < math.radians(2)


def test_a_tilted_turned_camera_sees_every_wall_and_the_robot() -> None:
    robot = Pose(0.5 * CELL_M, 1.6 * CELL_M, 1.2)
    found = seen(LAB1, camera(), robot)
    assert_same_walls(found.maze, LAB1)
    assert_pose_near(found.robot, robot)


def test_no_robot_in_view_is_none() -> None:
    found = seen(LAB1, camera(0, 0), None)
    assert_same_walls(found.maze, LAB1)
    assert found.robot is None


def test_a_robot_crossing_an_open_border_leaves_the_border_open() -> None:
    # Straddling the open border between (1, 2) and (2, 2), the body hides the slot's middle.
    robot = Pose(2 * CELL_M, 2.5 * CELL_M, 0.05)
    found = seen(LAB1, camera(), robot)
    assert not found.maze.v_walls[2, 2]
    assert_same_walls(found.maze, LAB1)
    assert_pose_near(found.robot, robot)


def test_a_robot_beside_a_wall_hides_its_side_but_not_the_wall() -> None:
    # 8 mm from the partition east of cell (0, 0): the body covers the wall's lower side.
    robot = Pose(CELL_M - 0.003 - 0.047 - 0.008, 0.5 * CELL_M, math.pi / 2)
    found = seen(LAB1, camera(9, 9), robot)
    assert found.maze.v_walls[0, 1]
    assert_same_walls(found.maze, LAB1)


def test_glare_on_a_wall_does_not_change_the_walls() -> None:
    cfg = camera()
    # The lamp's spot on the partition between (1, 2) and (1, 3), 0.4 of the lamps.
    cfg.scene.glare_gain, cfg.scene.glare_x_m, cfg.scene.glare_y_m = 0.4, 0.28, 0.55
    found = seen(LAB1, cfg, None)
    assert_same_walls(found.maze, LAB1)


def test_a_slot_beside_the_robot_in_a_sunlit_patch_is_judged_by_the_floor_near_it() -> None:
    # The camera over the maze's middle; the robot 7 mm west of the partition east of cell
    # (0, 1), so the slot's far side looks onto the body, and the sun saturates the top
    # and its lit face alike.
    cfg = camera(0, 0)
    cfg.exposure_dn = 215
    scene = cfg.scene
    scene.sun_gain, scene.sun_x_m, scene.sun_y_m, scene.sun_size_m = 1.8, 0.2, 0.28, [0.4, 0.4]
    robot = Pose(CELL_M - 0.003 - 0.047 - 0.010, 1.5 * CELL_M, math.pi / 2)
    found = seen(LAB1, cfg, robot)
    assert found.maze.v_walls[1, 1]
    assert_same_walls(found.maze, LAB1)
    assert_pose_near(found.robot, robot)


@pytest.mark.parametrize("angle_rad", [-0.4, 1.0])
def test_a_sunlit_patch_narrower_than_a_large_mazes_cells_across_its_outer_wall(
    angle_rad: float,
) -> None:
    # A 0.25 m wide patch over the south wall of a 5x13 maze: no wall top, and no outline.
    maze = random_maze(5, 13, np.random.default_rng(4))
    cfg = camera(5, 4)
    scene = cfg.scene
    scene.sun_gain, scene.sun_x_m, scene.sun_y_m = 1.6, 0.45, 0.1
    scene.sun_size_m, scene.sun_angle_rad = [0.25, 0.7], angle_rad
    found = seen(maze, cfg, Pose(1.5 * CELL_M, 6.5 * CELL_M, 0.3))
    assert_same_walls(found.maze, maze)


# Random scenes of the benchmark (seed, index) with a sunlit patch across an outer wall, a
# patch's corner beside one, saturated tops or glare in a patch.
HARD_SCENES = [(0, 4), (0, 23), (0, 26), (0, 61), (0, 73), (1, 10), (1, 57), (2, 19), (2, 94)]


@pytest.mark.parametrize(("seed", "index"), HARD_SCENES)
def test_random_sunlit_scenes_give_every_wall_and_the_robot(seed: int, index: int) -> None:
    rng = np.random.default_rng([seed, index])
    trial = random_trial(OverheadCameraConfig(), rng)
    assert trial.camera.scene.sun_gain > 0
    renderer = KitRenderer(trial.maze, trial.camera, SIZE_M)
    found = extract(renderer.render(trial.robot, rng), renderer.intrinsics)
    assert_same_walls(found.maze, trial.maze)
    assert_pose_near(found.robot, trial.robot)


def test_a_frame_without_a_maze_is_an_error_saying_so() -> None:
    renderer = KitRenderer(LAB1, camera(), SIZE_M)
    floor_only = np.full((960, 1280), 60, np.uint8) + np.random.default_rng(0).integers(
        0, 4, (960, 1280), dtype=np.uint8
    )
    with pytest.raises(ExtractionError, match="no maze found"):
        extract(floor_only, renderer.intrinsics)


def test_an_open_outer_wall_is_named_by_its_cell() -> None:
    h = LAB1.h_walls.copy()
    h[0, 2] = False  # the south side of cell (2, 0)
    gap = Maze(4, 4, h, LAB1.v_walls.copy(), name="gap")
    with pytest.raises(ExtractionError, match=r"south side of cell \(2, 0\)"):
        seen(gap, camera(), None)


def test_a_maze_partly_out_of_view_is_an_error_naming_the_slot() -> None:
    # Tilted 8 degrees east with the maze filling 95 % of the frame: the far (north-west)
    # corner's partition tops run off the image's top edge.
    cfg = camera(8, 3)
    cfg.mount.fill_fraction, cfg.mount.tilt_azimuth_rad = 0.95, 0.0
    with pytest.raises(ExtractionError, match=r"not all in view: the north side of cell \(0, 3\)"):
        seen(LAB1, cfg, None)
