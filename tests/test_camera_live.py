"""LivePoseSource: the robot's pose from a video file of rendered frames, and bad sources."""

from __future__ import annotations

import math
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from composed import compose_run
from test_camera_extract import LAB1, SIZE_M

from mazebot_lab.camera import calibration
from mazebot_lab.camera.live import LivePoseSource
from mazebot_lab.camera.pinhole import Intrinsics
from mazebot_lab.camera.render import KitRenderer
from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import Pose
from mazebot_lab.maze.model import Maze

FPS = 10
FRAMES = 30


def _camera() -> OverheadCameraConfig:
    # Half the default sensor (the lens scaled with it), tilted and turned.
    cfg = OverheadCameraConfig()
    cfg.width_px, cfg.height_px, cfg.focal_px = 640, 480, 500.0
    cfg.mount.tilt_rad = math.radians(6)
    cfg.mount.tilt_azimuth_rad = 0.5
    cfg.mount.turn_rad = math.radians(-4)
    return cfg


def _drive() -> list[Pose]:
    """Up the west column of lab1 from the start cell, weaving a little."""
    return [
        Pose(
            0.092 + 0.004 * math.sin(k / 5), 0.092 + 0.0115 * k, math.pi / 2 + 0.3 * math.sin(k / 7)
        )
        for k in range(FRAMES)
    ]


@pytest.fixture(scope="module")
def video(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Pose]]:
    cfg = _camera()
    renderer = KitRenderer(LAB1, cfg, SIZE_M)
    rng = np.random.default_rng(3)
    path = tmp_path_factory.mktemp("live") / "drive.avi"
    writer = cv2.VideoWriter(
        str(path), cv2.VideoWriter.fourcc(*"MJPG"), FPS, (cfg.width_px, cfg.height_px), False
    )
    assert writer.isOpened()
    truth = _drive()
    for pose in truth:
        writer.write(renderer.render(pose, rng))
    writer.release()
    return path, truth


def _play(src: LivePoseSource) -> dict[int, Pose]:
    """Every reading until the file ends, by the frame it came from."""
    seen: dict[int, Pose] = {}
    start = time.monotonic()
    while time.monotonic() - start < 30:
        ended = src.ended
        reading = src.latest(time.monotonic() - start)
        if reading is not None:
            assert src.frame_index not in seen  # a frame gives one reading
            seen[src.frame_index] = reading.pose
        if ended:
            return seen
        time.sleep(0.002)
    raise AssertionError("the video did not end")


def test_poses_from_a_video_of_a_moving_robot_match_the_truth(
    video: tuple[Path, list[Pose]],
) -> None:
    path, truth = video
    # The lens is the config's default (1280x960, f = 1000 px), scaled to the 640x480 frames.
    with LivePoseSource(str(path), maze=LAB1) as src:
        seen = _play(src)
        assert src.maze is not None
        assert np.array_equal(src.maze.h_walls, LAB1.h_walls)
        assert np.array_equal(src.maze.v_walls, LAB1.v_walls)
        assert src.frames_read == FRAMES
    # Paced at 10 frames a second, frames may come faster than they are looked at (the first
    # is the whole extraction; a loaded machine is slower), but a third give a pose and the last
    # frame always does.
    assert len(seen) >= FRAMES // 3 and FRAMES - 1 in seen
    for k, pose in seen.items():
        assert math.hypot(pose.x_m - truth[k].x_m, pose.y_m - truth[k].y_m) < 0.010, k
        assert abs(math.remainder(pose.theta_rad - truth[k].theta_rad, math.tau)) < math.radians(
            2
        ), k
    # The robot moved 0.33 m through the readings: they are not one frame's pose repeated.
    ys = [seen[k].y_m for k in sorted(seen)]
    assert ys[-1] - ys[0] > 0.25


def test_from_config_takes_the_source_the_calibration_and_the_body_height(
    video: tuple[Path, list[Pose]], tmp_path: Path
) -> None:
    path, truth = video
    lens = tmp_path / "lens.json"
    calibration.save(calibration.Calibration(Intrinsics.from_config(_camera()), 0.1, 5), lens)
    cfg = compose_run(["maze=lab1", f"camera.source={path}", f"camera.calibration={lens}"])
    with LivePoseSource.from_config(cfg, LAB1) as src:
        seen = _play(src)
    assert len(seen) >= FRAMES // 2
    for k, pose in seen.items():
        assert math.hypot(pose.x_m - truth[k].x_m, pose.y_m - truth[k].y_m) < 0.010, k


def test_readings_carry_the_callers_time_and_the_cell(video: tuple[Path, list[Pose]]) -> None:
    path, _ = video
    with LivePoseSource(str(path), pace=False) as src:
        reading = None
        start = time.monotonic()
        while reading is None and time.monotonic() - start < 20:
            reading = src.latest(12.5)
            time.sleep(0.002)
    assert reading is not None
    assert reading.t_s == 12.5
    assert reading.cell == (0, round((reading.pose.y_m - 0.092) / 0.184))


def test_latest_does_not_wait_for_a_frame(video: tuple[Path, list[Pose]]) -> None:
    path, _ = video
    with LivePoseSource(str(path), pace=False) as src:
        _play(src)
        # Every frame read and the newest looked at: None at once, not a wait for the next.
        t0 = time.perf_counter()
        answers = [src.latest(1.0) for _ in range(100)]
        assert answers == [None] * 100
        assert time.perf_counter() - t0 < 0.05


def test_close_stops_the_reader_mid_file(video: tuple[Path, list[Pose]]) -> None:
    path, _ = video
    src = LivePoseSource(str(path))  # paced: 3 s of frames
    time.sleep(0.2)
    t0 = time.perf_counter()
    src.close()
    assert time.perf_counter() - t0 < 1.0
    assert src.ended and src.frames_read < FRAMES
    src.close()  # a second close does nothing


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("device:x", "not device:N"),
        ("sim", "has no frames to read"),
        ("no/such/video.avi", "no such video file"),
    ],
)
def test_a_bad_source_is_a_one_line_error_naming_it(spec: str, says: str) -> None:
    with pytest.raises(BadInputError, match=says) as err:
        LivePoseSource(spec)
    assert spec in str(err.value) and "\n" not in str(err.value)


def test_a_file_that_is_not_a_video_is_a_clear_error(tmp_path: Path) -> None:
    notes = tmp_path / "notes.avi"
    notes.write_text("not a video\n")
    with pytest.raises(BadInputError) as err, LivePoseSource(str(notes)) as src:
        start = time.monotonic()
        while time.monotonic() - start < 10:
            src.latest(0.0)
            time.sleep(0.01)
    message = str(err.value)
    assert "notes.avi" in message and "\n" not in message
    assert "cannot open" in message or "gave no frame" in message


def test_a_video_without_a_maze_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "floor.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), FPS, (320, 240), False)
    rng = np.random.default_rng(0)
    for _ in range(5):
        writer.write(np.clip(rng.normal(60, 3, (240, 320)), 0, 255).astype(np.uint8))
    writer.release()
    with (
        pytest.raises(BadInputError, match="no maze in its frames: no maze found"),
        LivePoseSource(str(path), pace=False) as src,
    ):
        _play(src)


def test_a_maze_of_another_size_than_the_runs_is_an_error(
    video: tuple[Path, list[Pose]],
) -> None:
    path, _ = video
    with (
        pytest.raises(BadInputError, match="sees a 4x4 maze, the run's maze is 5x5"),
        LivePoseSource(str(path), maze=Maze.empty(5, 5), pace=False) as src,
    ):
        _play(src)


class _FlakyCamera:
    """A camera (device:N) that drops frames: three misses, the video's frames, then none."""

    def __init__(self, path: Path):
        self._frames: list[object] = [None] * 3
        capture = cv2.VideoCapture(str(path))
        while True:
            ok, frame = capture.read()
            if not ok:
                break
            self._frames.append(frame)
        capture.release()
        self.released = False

    def read(self) -> tuple[bool, object]:
        time.sleep(0.01)
        frame = self._frames.pop(0) if self._frames else None
        return frame is not None, frame

    def get(self, prop: int) -> float:
        return 0.0

    def release(self) -> None:
        self.released = True


def test_a_camera_that_drops_frames_keeps_going_and_ends_when_gone(
    video: tuple[Path, list[Pose]], monkeypatch: pytest.MonkeyPatch
) -> None:
    path, truth = video
    camera = _FlakyCamera(path)
    monkeypatch.setattr("mazebot_lab.camera.live.source.open_source", lambda spec: camera)
    with LivePoseSource("device:0") as src:
        seen = _play(src)
        assert src.frames_read == FRAMES
    assert camera.released
    assert len(seen) >= 3
    for k, pose in seen.items():
        assert math.hypot(pose.x_m - truth[k].x_m, pose.y_m - truth[k].y_m) < 0.010, k
