"""Writing and loading a run log (DESIGN section 6: loading at least 100k messages/s).

A synthetic log of the 20 Hz topics a run records (reflectance, magnetometer, encoders,
control state, the true pose with its Foxglove transform, and the Foxglove trail once a
second), about 200k messages, is written through the Recorder (JSON and protobuf encoding
included) and loaded into pandas. Side by side, the same ticks without the pose show what
the pose and its Foxglove messages cost. Prints msg/s and writes
benchmarks/results/log_load.json.
Usage: python benchmarks/bench_log_load.py [--messages 200000] [--seed 0] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mazebot_lab.geometry import Pose
from mazebot_lab.logs.loader import load_log, load_topic, read_info
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.recover import recover
from mazebot_lab.logs.topics import (
    CONTROL_STATE,
    ENCODERS,
    MAGNETOMETER,
    REFLECTANCE,
    SCENE_TRAIL,
    TF,
    TRUTH_POSE,
)
from mazebot_lab.robot.frames import MotorCommand, SensorFrame

RESULTS = Path(__file__).parent / "results" / "log_load.json"
PERIOD_NS = 50_000_000  # 20 Hz
TOPICS_PER_TICK = 6  # reflectance, magnetometer, encoders, state, pose, /tf


def best_of(repeats: int, job: Callable[[], Any]) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        job()
        times.append(time.perf_counter() - start)
    return min(times)


def synthetic_frames(ticks: int, rng: np.random.Generator) -> list[SensorFrame]:
    td = rng.integers(0, 2001, size=(ticks, 4))
    mag = np.round(rng.normal(0.0, 200.0, size=(ticks, 3)), 2)
    enc = np.cumsum(rng.integers(0, 2, size=(ticks, 2)), axis=0)
    return [
        SensorFrame(
            i * PERIOD_NS / 1e9,
            (int(td[i, 0]), int(td[i, 1]), int(td[i, 2]), int(td[i, 3])),
            (float(mag[i, 0]), float(mag[i, 1]), float(mag[i, 2])),
            int(enc[i, 0]),
            int(enc[i, 1]),
        )
        for i in range(ticks)
    ]


def record(path: Path, frames: list[SensorFrame], poses: bool = True) -> None:
    command = MotorCommand(90, 90, 1, 1)
    with Recorder(path, {"config": "benchmark: true\n", "seed": "0"}) as rec:
        for i, frame in enumerate(frames):
            t_ns = i * PERIOD_NS
            rec.write_frame(t_ns, frame, (frame.enc_left % 15, frame.enc_right % 15))
            rec.write_control_state(t_ns, "exit_cell", i // 40, 0, "KD", command)
            if poses:  # a robot driving a 1 m square at 0.1 m/s
                s_m = (i * 0.005) % 4.0
                x_m, y_m = (s_m, 0.0) if s_m < 1 else (1.0, s_m - 1) if s_m < 2 else (0.5, 0.5)
                rec.write_pose(t_ns, Pose(x_m, y_m, 0.1 * i), (int(x_m / 0.184), 0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--messages", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    ticks = args.messages // TOPICS_PER_TICK
    n = ticks * TOPICS_PER_TICK
    frames = synthetic_frames(ticks, np.random.default_rng(args.seed))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.mcap"
        no_pose_s = best_of(args.repeats, lambda: record(path, frames, poses=False))
        write_s = best_of(args.repeats, lambda: record(path, frames))
        load_s = best_of(args.repeats, lambda: load_log(path))
        topic_s = best_of(args.repeats, lambda: load_topic(path, REFLECTANCE))
        info_s = best_of(args.repeats, lambda: read_info(path))
        recover_s = best_of(args.repeats, lambda: recover(path, Path(tmp) / "copy.mcap"))
        log = load_log(path)
        assert all(
            len(log[t]) == ticks
            for t in (REFLECTANCE, MAGNETOMETER, ENCODERS, CONTROL_STATE, TRUTH_POSE, TF)
        )
        trail_messages = len(log.get(SCENE_TRAIL, ()))
        file_bytes = path.stat().st_size
    clock_calls = 1_000_000
    clock_s = best_of(args.repeats, lambda: [time.monotonic() for _ in range(clock_calls)])
    results = {
        "messages": n + trail_messages,
        "file_MiB": round(file_bytes / 2**20, 2),
        "write_msg_per_s": round(n / write_s),
        "load_log_msg_per_s": round(n / load_s),
        "load_topic_msg_per_s": round(n / topic_s),  # the whole file is read for one topic
        "info_msg_per_s": round(n / info_s),
        "recover_msg_per_s": round(n / recover_s),
        "write_us_per_msg": round(write_s / n * 1e6, 2),
        "write_s": round(write_s, 3),
        "write_without_pose_s": round(no_pose_s, 3),  # 4 topics a tick instead of 6 (+ trail)
        "tick_us": round(write_s / ticks * 1e6, 1),
        "tick_without_pose_us": round(no_pose_s / ticks * 1e6, 1),
        "monotonic_ns_per_call": round(clock_s / clock_calls * 1e9, 1),
    }
    for key, value in results.items():
        print(f"{key:>24}: {value}")
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
