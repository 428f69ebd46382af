"""The overhead camera: render, pose and extraction times, and the extractor's accuracy.

Times are for 1280x960 frames on one core (OpenCV's threads off): wall-clock, and this
thread's CPU time, which a loaded machine inflates less. The accuracy runs the
extractor on rendered random scenes (mazes 4x4 to 16x16, tilt and turn up to 10 degrees,
lamp gradient, sunlit patch, glare, noise): a scene counts for the walls when every slot is
right, for the pose when the robot is within 10 mm and 2 degrees. Scene k of a run is drawn
from the generator seeded (seed, k). Prints a table and writes benchmarks/results/camera.json
(camera_seedN.json for a seed other than 0).

    python benchmarks/bench_camera.py [--images 100] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import cv2
import numpy as np

from mazebot_lab.camera.extract import extract
from mazebot_lab.camera.marker import MarkerLocator
from mazebot_lab.camera.render import KitRenderer, maze_size_m
from mazebot_lab.camera.trials import random_trial
from mazebot_lab.config.schema import OverheadCameraConfig, RobotConfig
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import Pose

RESULTS = Path(__file__).parent / "results" / "camera.json"
BODY = RobotConfig()
SIZE_M = (BODY.body_length_m, BODY.body_width_m, BODY.body_height_m)


def _median_ms(times_s: list[float]) -> float:
    return float(np.median(times_s) * 1000)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--images", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    load_before = os.getloadavg()[0]
    render_s, extract_s, pose_s = [], [], []
    extract_cpu_s, pose_cpu_s = [], []  # this thread's CPU time: less of the machine's load
    walls_ok = pose_ok = robot_seen = 0
    failures: dict[str, int] = {}
    pos_err_mm, head_err_deg = [], []
    for image in range(args.images):
        # Each scene its own generator: the scenes do not depend on what was found before.
        rng = np.random.default_rng([args.seed, image])
        trial = random_trial(OverheadCameraConfig(), rng)
        renderer = KitRenderer(trial.maze, trial.camera, SIZE_M)
        t0 = time.perf_counter()
        frame = renderer.render(trial.robot, rng)
        render_s.append(time.perf_counter() - t0)
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            found = extract(frame, renderer.intrinsics)
        except BadInputError as err:
            extract_s.append(time.perf_counter() - t0)
            extract_cpu_s.append(time.thread_time() - c0)
            key = str(err).split(":")[0]
            failures[key] = failures.get(key, 0) + 1
            continue
        extract_s.append(time.perf_counter() - t0)
        extract_cpu_s.append(time.thread_time() - c0)
        m, truth = found.maze, trial.maze
        same = (m.width, m.height) == (truth.width, truth.height)
        walls_ok += bool(
            same
            and np.array_equal(m.h_walls, truth.h_walls)
            and np.array_equal(m.v_walls, truth.v_walls)
        )
        if found.robot is None:
            continue
        robot_seen += 1
        r = found.robot
        err_m = math.hypot(r.x_m - trial.robot.x_m, r.y_m - trial.robot.y_m)
        err_rad = abs(math.remainder(r.theta_rad - trial.robot.theta_rad, math.tau))
        pos_err_mm.append(err_m * 1000)
        head_err_deg.append(math.degrees(err_rad))
        pose_ok += bool(err_m <= 0.010 and err_rad <= math.radians(2))
        # A frame's pose, as in the loop: the camera's pose known, the last pose nearby.
        locator = MarkerLocator(
            found.pose, found.intrinsics, BODY.body_height_m, (0.0, 0.0, *maze_size_m(truth))
        )
        moved = Pose(trial.robot.x_m + 0.01, trial.robot.y_m, trial.robot.theta_rad + 0.05)
        next_frame = renderer.render(moved, rng)
        t0, c0 = time.perf_counter(), time.thread_time()
        locator.locate(next_frame, r)
        pose_s.append(time.perf_counter() - t0)
        pose_cpu_s.append(time.thread_time() - c0)
    n = args.images
    result = {
        "images": n,
        "seed": args.seed,
        "render_ms_median": _median_ms(render_s),
        "extract_ms_median": _median_ms(extract_s),
        "extract_ms_max": float(np.max(extract_s) * 1000),
        "pose_ms_median": _median_ms(pose_s) if pose_s else None,
        "extract_cpu_ms_median": _median_ms(extract_cpu_s),
        "pose_cpu_ms_median": _median_ms(pose_cpu_s) if pose_cpu_s else None,
        "load_average": [load_before, os.getloadavg()[0]],
        "walls_right_rate": walls_ok / n,
        "pose_right_rate": pose_ok / n,
        "robot_seen_rate": robot_seen / n,
        "position_error_mm_median": float(np.median(pos_err_mm)) if pos_err_mm else None,
        "heading_error_deg_median": float(np.median(head_err_deg)) if head_err_deg else None,
        "failures": failures,
    }
    print(f"{'quantity':<36}{'value':>10}  target")
    rows = [
        ("render, median (ms)", result["render_ms_median"], "< 100"),
        ("pose in a frame, median (ms)", result["pose_ms_median"], "<= 10"),
        ("whole extraction, median (ms)", result["extract_ms_median"], "<= 200"),
        ("whole extraction, max (ms)", result["extract_ms_max"], ""),
        ("pose, CPU time, median (ms)", result["pose_cpu_ms_median"], "<= 10"),
        ("extraction, CPU time, median (ms)", result["extract_cpu_ms_median"], "<= 200"),
        ("every wall right (rate)", result["walls_right_rate"], ">= 0.99"),
        ("pose within 10 mm, 2 deg (rate)", result["pose_right_rate"], ">= 0.95"),
        ("robot found (rate)", result["robot_seen_rate"], ""),
        ("position error, median (mm)", result["position_error_mm_median"], ""),
        ("heading error, median (deg)", result["heading_error_deg_median"], ""),
    ]
    for name, value, target in rows:
        shown = "-" if value is None else f"{value:.3f}"
        print(f"{name:<36}{shown:>10}  {target}")
    print(f"load average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after")
    for why, count in sorted(failures.items()):
        print(f"  failed: {count} x {why}")
    out = RESULTS if args.seed == 0 else RESULTS.with_name(f"camera_seed{args.seed}.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
