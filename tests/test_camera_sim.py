"""sensors.camera.mode=image: the closed loop takes the robot's pose from rendered frames."""

from __future__ import annotations

import json
import math
from pathlib import Path

from mcap.reader import make_reader
from subprocesses import python_m


def test_lab1_reaches_a_target_with_poses_from_frames(tmp_path: Path) -> None:
    # Three cells and a turn (the whole of lab1 takes 23 s of simulated time, 230 frames).
    done = python_m(
        "mazebot_lab",
        "maze=lab1",
        "sensors.camera.mode=image",
        "task.target=[1,2]",
        f"hydra.run.dir={tmp_path}",
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["outcome"] == "reached_target"
    camera, truth = {}, {}
    with (tmp_path / "run.mcap").open("rb") as f:
        reader = make_reader(f)
        summary_record = reader.get_summary()
        assert summary_record is not None
        # The frames go into the log only when asked (sensors.camera.image_log_hz).
        assert "/camera/image" not in {c.topic for c in summary_record.channels.values()}
        for _, channel, message in reader.iter_messages(topics=["/camera/pose", "/truth/pose"]):
            (camera if channel.topic == "/camera/pose" else truth)[message.log_time] = json.loads(
                message.data
            )
    # 10 Hz over the run, every frame with the marker found.
    assert len(camera) >= 10 * summary["sim_time_s"] - 1
    errors = [
        math.hypot(seen["x_m"] - truth[t]["x_m"], seen["y_m"] - truth[t]["y_m"])
        for t, seen in camera.items()
        if t in truth
    ]
    assert len(errors) > 30 and max(errors) < 0.005


def test_an_unknown_camera_mode_is_exit_2_naming_it(tmp_path: Path) -> None:
    done = python_m(
        "mazebot_lab", "maze=lab1", "sensors.camera.mode=photo", f"hydra.run.dir={tmp_path}"
    )
    assert done.returncode == 2
    assert "sensors.camera.mode" in done.stderr and "'photo'" in done.stderr
