"""python -m mazebot_lab.camera as a user runs it: extract, overlay, render, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest
from composed import compose_run
from subprocesses import ROOT, python_m

from mazebot_lab.errors import BadInputError, MazeFormatError
from mazebot_lab.maze.load import load_maze, load_maze_file

PHOTO = ROOT / "docs" / "figures" / "camera_photo.png"
LAB1 = """\
o---o---o---o---o
|               |
o---o---o---o   o
|           |   |
o   o   o   o   o
|   |       |   |
o   o   o   o   o
|   |           |
o---o---o---o---o
"""


def test_extract_writes_the_maze_and_prints_one_json_line(tmp_path: Path) -> None:
    out = tmp_path / "seen.txt"
    done = python_m("mazebot_lab.camera", "extract", str(PHOTO), "-o", str(out))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert len(lines) == 1
    seen = json.loads(lines[0])
    assert (seen["width"], seen["height"]) == (4, 4)
    robot = seen["robot"]
    # The photo was rendered with the robot at (0.092, 0.300) m heading 1.45 rad.
    assert abs(robot["x_m"] - 0.092) < 0.01 and abs(robot["y_m"] - 0.300) < 0.01
    assert abs(robot["theta_rad"] - 1.45) < 0.035
    assert robot["cell"] == [0, 1]
    assert out.read_text() == LAB1
    load_maze_file(out)  # the project's own reader takes it back


def test_a_file_that_is_not_an_image_is_exit_2_with_one_error_line(tmp_path: Path) -> None:
    notes = tmp_path / "notes.png"
    notes.write_text("not a picture")
    done = python_m("mazebot_lab.camera", "extract", str(notes))
    assert done.returncode == 2
    assert done.stderr.startswith("error: ") and len(done.stderr.strip().splitlines()) == 1
    assert "not an image" in done.stderr


def test_a_photo_without_a_maze_is_exit_2_saying_no_maze_found(tmp_path: Path) -> None:
    blank = tmp_path / "floor.png"
    cv2.imwrite(str(blank), cv2.resize(cv2.imread(str(PHOTO), 0)[:40, :40], (640, 480)))
    done = python_m("mazebot_lab.camera", "extract", str(blank))
    assert done.returncode == 2
    assert "no maze found" in done.stderr and "Traceback" not in done.stderr


def test_render_then_overlay_draws_over_the_photo(tmp_path: Path) -> None:
    maze = tmp_path / "lab1.txt"
    maze.write_text(LAB1)
    photo, drawn = tmp_path / "photo.png", tmp_path / "overlay.png"
    done = python_m("mazebot_lab.camera", "render", str(maze), str(photo), "--tilt-deg", "5")
    assert done.returncode == 0, done.stderr
    done = python_m("mazebot_lab.camera", "overlay", str(photo), str(drawn))
    assert done.returncode == 0, done.stderr
    image = cv2.imread(str(drawn))
    assert image.shape == (960, 1280, 3)
    # The walls are drawn in green: some pixels are far greener than they are red or blue.
    green = (image[..., 1].astype(int) - image[..., 2].astype(int)) > 100
    assert green.sum() > 1000


def test_watch_a_video_prints_the_maze_then_a_pose_per_frame(tmp_path: Path) -> None:
    photo = cv2.imread(str(PHOTO))
    video = tmp_path / "run.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (640, 480))
    for _ in range(3):
        writer.write(photo)
    writer.release()
    done = python_m("mazebot_lab.camera", "watch", str(video))
    assert done.returncode == 0, done.stderr
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    assert lines[0] == {"width": 4, "height": 4}
    assert [line["frame"] for line in lines[1:]] == [0, 1, 2]
    for line in lines[1:]:
        assert line["robot"]["cell"] == [0, 1]
        assert abs(line["robot"]["y_m"] - 0.300) < 0.01


def test_watch_a_camera_that_is_not_there_is_exit_2_with_one_error_line() -> None:
    done = python_m("mazebot_lab.camera", "watch", "device:99")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "error: camera.source 'device:99': OpenCV cannot open the camera device 99"
    ]


def test_maze_image_reads_the_photo_through_the_runs_camera() -> None:
    # maze=image takes the lens of the run's camera config (conf/camera/webcam.yaml unless
    # overridden), not one of its own: a barrel-distorted lens misreads the same photo.
    cfg = compose_run(["maze=image"])
    maze = load_maze(cfg.maze, ROOT, cfg.camera)
    assert (maze.width, maze.height, maze.start) == (4, 4, (0, 1))
    wrong = compose_run(["maze=image", "camera.distortion=[0.6,0,0,0,0]"])
    with pytest.raises(BadInputError, match="not closed"):
        load_maze(wrong.maze, ROOT, wrong.camera)
    with pytest.raises(MazeFormatError, match="no camera config"):
        load_maze(cfg.maze, ROOT)
