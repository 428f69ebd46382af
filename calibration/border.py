"""Evidence for section 6.3's border detection in the model: where the magnetometer's y
axis dips below -300 uT (and below the controller's hold_below_uT), where the side sensors
see a post's glint, and how many 20 Hz readings per border crossing the detector fires on
(y below -300 uT with both posts seen during the dip, the controller's within_dip pairing)
and how many of them see both posts in the same reading.

    python calibration/border.py [--passes N] [--seed S]

prints the numbers and writes calibration/border.json. Positions are given as s, the side
sensors' distance past the border (cm, along the direction of travel); they sit at the
robot's front face.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from table3 import compose, space_of

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import ControlFrame, whole_uT
from mazebot_lab.robot.localization import BOTH_POSTS, posts_in_frame, y_and_posts
from mazebot_lab.sim.magnetometer import Magnetometer
from mazebot_lab.sim.reflectance import ReflectanceArray

HERE = Path(__file__).resolve().parent
LENGTH_CELLS = 6
SPEED_MPS = 0.12
LATERAL_CM = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)


def corridor(walled: bool) -> Maze:
    """A straight corridor of LENGTH_CELLS cells going north in the middle column of a
    3-wide maze: partitions on both sides (walled) or none (open sides)."""
    maze = Maze.empty(3, LENGTH_CELLS)
    v = maze.v_walls.copy()
    h = maze.h_walls.copy()
    if walled:
        v[:, 1] = True
        v[:, 2] = True
    return maze.with_walls(h, v)


def side_sensor_x_m(cfg: RunConfig) -> float:
    half_body = cfg.robot.body_width_m / 2
    return max(m.x_m for m in cfg.robot.sensors if abs(m.y_m) >= half_body - 1e-9)


def pose_at(travel_m: float, lateral_m: float, north: bool) -> Pose:
    """A robot on the corridor's line, ``travel_m`` from the first cell's centre."""
    x = 1.5 * CELL_M + lateral_m
    if north:
        return Pose(x, 0.5 * CELL_M + travel_m, math.pi / 2)
    return Pose(x, (LENGTH_CELLS - 0.5) * CELL_M - travel_m, -math.pi / 2)


def crossings_m(cfg: RunConfig) -> np.ndarray:
    """Travel (m) at which the side sensors are over each inner border."""
    return np.arange(1, LENGTH_CELLS) * CELL_M - 0.5 * CELL_M - side_sensor_x_m(cfg)


def dip_windows(
    cfg: RunConfig, seed: int, threshold_uT: float | None = None
) -> list[dict[str, object]]:
    """Noise-free: the runs of y < threshold along the line, as s ranges around each border
    (threshold: the border's, controller.border.y_threshold_uT, unless given)."""
    if threshold_uT is None:
        threshold_uT = cfg.controller.border.y_threshold_uT
    rng = np.random.default_rng(seed)
    mag = Magnetometer(corridor(True), cfg.landmarks, cfg.sensors.magnetometer, cfg.robot, rng)
    travel = np.arange(0.0, (LENGTH_CELLS - 1) * CELL_M, 0.0005)
    borders = crossings_m(cfg)
    rows: list[dict[str, object]] = []
    for north in (True, False):
        for lateral_cm in LATERAL_CM:
            poses = [pose_at(t, lateral_cm / 100, north) for t in travel]
            xy = np.array([[p.x_m, p.y_m] for p in poses])
            theta = np.array([p.theta_rad for p in poses])
            y = mag.field_uT(xy, theta)[:, 1]
            below = y < threshold_uT
            # Runs of True, a run cut by either end of the line included.
            padded = np.concatenate([[False], below, [False]]).astype(np.int8)
            edges = np.flatnonzero(np.diff(padded))
            runs = list(zip(edges[0::2].tolist(), (edges[1::2] - 1).tolist(), strict=True))
            windows = []
            stray = 0
            for a, b in runs:
                centre = 0.5 * (travel[a] + travel[b])
                k = int(np.argmin(np.abs(borders - centre)))
                s0, s1 = (travel[a] - borders[k]) * 100, (travel[b] - borders[k]) * 100
                if abs(s0) > 6.0 or abs(s1) > 6.0:
                    stray += 1
                windows.append((round(float(s0), 2), round(float(s1), 2)))
            rows.append(
                {
                    "direction": "north" if north else "south",
                    "lateral_cm": lateral_cm,
                    "crossings": len(borders),
                    "dips": len(runs),
                    "stray_dips": stray,
                    "s_window_cm": [
                        min(w[0] for w in windows) if windows else None,
                        max(w[1] for w in windows) if windows else None,
                    ],
                    "narrowest_cm": min((w[1] - w[0] for w in windows), default=0.0),
                    "y_min_uT": float(y.min()),
                }
            )
    return rows


def detections(cfg: RunConfig, passes: int, seed: int) -> list[dict[str, object]]:
    """Drives along the corridor at SPEED_MPS and 20 Hz: per border crossing, the readings
    the within_dip detector fires on and those seeing the dip and both posts at once; and
    the s range over which a side sensor reads a post (td within Table 4's 0-38/0-39)."""
    rng = np.random.default_rng(seed)
    params = params_from_config(cfg)
    step_m = SPEED_MPS / cfg.controller.loop_rate_hz
    borders = crossings_m(cfg)
    rows: list[dict[str, object]] = []
    for walled in (True, False):
        maze = corridor(walled)
        space = space_of(maze, cfg)
        for north in (True, False):
            for lateral_range_cm in ((0.0, 1.0), (1.0, 2.0), (2.0, 3.0)):
                fired: list[int] = []
                same: list[int] = []
                glint_s: list[float] = []
                stray = 0
                for _ in range(passes):
                    sensors = ReflectanceArray(
                        cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng
                    )
                    mag = Magnetometer(
                        maze, cfg.landmarks, cfg.sensors.magnetometer, cfg.robot, rng
                    )
                    lateral_m = rng.choice([-1, 1]) * rng.uniform(*lateral_range_cm) / 100
                    travel = np.arange(rng.uniform(0, step_m), borders[-1] + 0.05, step_m)
                    per_fired = np.zeros(len(borders), dtype=int)
                    per_same = np.zeros(len(borders), dtype=int)
                    seen = 0
                    for k, t in enumerate(travel):
                        pose = pose_at(float(t), lateral_m, north)
                        td = sensors.read(space, pose, k * 0.05, rng).td_us
                        mag_uT = mag.read(pose, rng)
                        frame = ControlFrame(
                            td_us=(round(td[0]), round(td[1]), round(td[2]), round(td[3])),
                            mag_uT=(whole_uT(mag_uT[0]), whole_uT(mag_uT[1]), whole_uT(mag_uT[2])),
                            enc_left=0,
                            enc_right=0,
                        )
                        posts = posts_in_frame(frame, params)
                        nearest = int(np.argmin(np.abs(borders - t)))
                        s_cm = (t - borders[nearest]) * 100
                        if posts and not walled:
                            glint_s.append(float(s_cm))
                        found, seen = y_and_posts(frame, params, seen)  # within_dip pairing
                        if found:
                            if abs(s_cm) <= 4.0:
                                per_fired[nearest] += 1
                                per_same[nearest] += posts == BOTH_POSTS
                            else:
                                stray += 1
                    fired += per_fired.tolist()
                    same += per_same.tolist()
                f, sf = np.array(fired), np.array(same)
                row: dict[str, object] = {
                    "side_partitions": walled,
                    "direction": "north" if north else "south",
                    "lateral_cm": list(lateral_range_cm),
                    "crossings": len(f),
                    "detected": float(np.mean(f >= 1)),
                    "fired_readings_mean": float(f.mean()),
                    "same_frame_detected": float(np.mean(sf >= 1)),
                    "stray_detections": stray,
                }
                if glint_s:
                    row["glint_s_cm"] = [
                        round(float(np.min(glint_s)), 2),
                        round(float(np.max(glint_s)), 2),
                    ]
                rows.append(row)
    return rows


def evidence(passes: int, seed: int) -> dict[str, object]:
    cfg = compose(["lighting=standard"])
    return {
        "speed_mps": SPEED_MPS,
        "magnetometer_x_m": cfg.robot.magnetometer_x_m,
        "side_sensor_x_m": side_sensor_x_m(cfg),
        "hold_below_uT": cfg.controller.hold_below_uT,
        "dip_windows": dip_windows(cfg, seed),
        "hold_windows": dip_windows(cfg, seed, cfg.controller.hold_below_uT),
        "detections": detections(cfg, passes, seed),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=40, help="drives per case")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=HERE / "border.json")
    args = parser.parse_args()
    ev = evidence(args.passes, args.seed)
    print("y < -300 uT windows, s = side sensors past the border (cm):")
    for r in ev["dip_windows"]:  # type: ignore[attr-defined]
        print(f"  {r}")
    print(f"y < hold_below_uT ({ev['hold_below_uT']} uT) windows:")
    for r in ev["hold_windows"]:  # type: ignore[attr-defined]
        print(f"  {r}")
    print(f"border detections per crossing at {SPEED_MPS} m/s, 20 Hz:")
    for r in ev["detections"]:  # type: ignore[attr-defined]
        print(f"  {r}")
    args.out.write_text(json.dumps(ev, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
