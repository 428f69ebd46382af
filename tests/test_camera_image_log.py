"""sensors.camera.image_log_hz: the image-mode camera's frames in the log, as Foxglove's
CompressedImage with the lens as CameraCalibration, and read back by the pandas loader."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from subprocesses import python_m
from test_camera_extract import LAB1

from mazebot_lab.camera.extract import extract
from mazebot_lab.camera.pinhole import Intrinsics
from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import load_log, load_topic
from mazebot_lab.logs.recorder import Recorder


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run_dir = tmp_path_factory.mktemp("image_log")
    done = python_m(
        "mazebot_lab",
        "maze=lab1",
        "sensors.camera.mode=image",
        "sensors.camera.image_log_hz=2",
        "task.target=[0,1]",  # one cell: about 2 s of sim time
        f"hydra.run.dir={run_dir}",
    )
    assert done.returncode == 0, done.stderr
    return run_dir / "run.mcap"


def test_frames_and_the_lens_are_foxglove_messages_at_the_rate_asked(log: Path) -> None:
    with log.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        assert schemas["/camera/image"].name == "foxglove.CompressedImage"
        assert schemas["/camera/calibration"].name == "foxglove.CameraCalibration"
        assert {schemas[t].encoding for t in ("/camera/image", "/camera/calibration")} == {
            "protobuf"
        }
    frames = load_topic(log, "/camera/image")
    times = frames.index.to_numpy()
    # The camera takes 10 frames a second; every fifth goes into the log, from t = 0.
    assert len(times) >= 4
    assert np.allclose(times, np.arange(len(times)) * 0.5, atol=0.011)
    assert set(frames["format"]) == {"jpeg"} and set(frames["frame_id"]) == {"camera"}
    lens = load_topic(log, "/camera/calibration")
    assert np.allclose(lens.index.to_numpy(), times)  # each frame with its lens
    first = lens.iloc[0]
    expected = Intrinsics.from_config(OverheadCameraConfig())
    assert (first["width"], first["height"]) == (expected.width_px, expected.height_px)
    assert first["distortion_model"] == "plumb_bob"
    assert np.allclose(np.reshape(first["K"], (3, 3)), expected.matrix)
    assert np.allclose(first["D"], expected.distortion)


def test_the_loader_reads_every_topic_with_images_as_metadata(log: Path) -> None:
    topics = load_log(log)
    assert {"/camera/image", "/camera/calibration", "/camera/pose", "/truth/pose"} <= set(topics)
    frames = topics["/camera/image"]
    assert list(frames.columns) == ["frame_id", "format", "bytes"]  # no pixels
    assert (frames["bytes"] > 10_000).all()


def test_the_logged_frames_are_the_cameras_view_of_the_run(log: Path) -> None:
    frames = load_topic(log, "/camera/image", images=True)
    first = frames["image"].iloc[0]
    assert first.shape == (960, 1280) and first.dtype == np.uint8
    # The extractor finds lab1 and the robot in its start cell in the logged JPEG.
    found = extract(first, Intrinsics.from_config(OverheadCameraConfig()))
    assert np.array_equal(found.maze.h_walls, LAB1.h_walls)
    assert np.array_equal(found.maze.v_walls, LAB1.v_walls)
    truth = load_topic(log, "/truth/pose")
    start = truth.iloc[0]
    assert found.robot is not None
    assert math.hypot(found.robot.x_m - start["x_m"], found.robot.y_m - start["y_m"]) < 0.01
    # The robot moved between the first and the last frame logged.
    assert not np.array_equal(first, frames["image"].iloc[-1])


@pytest.mark.parametrize(
    ("overrides", "says"),
    [
        (["sensors.camera.image_log_hz=2"], "only sensors.camera.mode=image renders"),
        (
            ["sensors.camera.mode=image", "sensors.camera.image_log_hz=20"],
            "is above the camera's frame rate",
        ),
        (["sensors.camera.image_log_hz=-1"], "outside its range"),
    ],
)
def test_a_rate_that_cannot_be_kept_is_exit_2_naming_the_key(
    overrides: list[str], says: str, tmp_path: Path
) -> None:
    done = python_m("mazebot_lab", "maze=lab1", *overrides, f"hydra.run.dir={tmp_path}")
    assert done.returncode == 2, done.stderr
    assert "sensors.camera.image_log_hz" in done.stderr and says in done.stderr
    assert "Traceback" not in done.stderr


def test_a_frame_that_is_not_an_image_loads_as_metadata_and_fails_clearly_as_pixels(
    tmp_path: Path,
) -> None:
    path = tmp_path / "run.mcap"
    eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    with Recorder(path, {}) as rec:
        rec.write_camera_image(0, b"not a jpeg", (8, 6), eye, [0.0] * 5)
    assert load_topic(path, "/camera/image")["bytes"].tolist() == [10]
    with pytest.raises(
        LogError, match=r"does not decode: its jpeg data \(10 bytes\) is not an image"
    ):
        load_topic(path, "/camera/image", images=True)
