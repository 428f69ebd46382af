"""Evidence for section 6.3's border detection in the model: where the magnetometer's y
axis dips below -300 uT, and how many 20 Hz readings per border crossing see the dip and
both side sensors on the posts at the same time.

    python calibration/border.py [--passes N] [--seed S]

prints the numbers and writes calibration/border.json. Positions are given as s, the side
sensors' distance past the border (cm, along the direction of travel); the robot's front
is 1.5 cm ahead of them.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from table3 import compose

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.sim.magnetometer import Magnetometer
from mazebot_lab.sim.reflectance import ReflectanceArray
from mazebot_lab.sim.world import build_space

HERE = Path(__file__).resolve().parent
LENGTH_CELLS = 6
Y_THRESHOLD_UT = -300.0
POST_LEFT_US, POST_RIGHT_US = 38.0, 39.0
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


def dip_windows(cfg: RunConfig, seed: int) -> list[dict[str, object]]:
    """Noise-free: the runs of y < -300 uT along the line, as s ranges around each border."""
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
            below = y < Y_THRESHOLD_UT
            edges = np.flatnonzero(np.diff(below.astype(np.int8)))
            starts = [int(i) + 1 for i in edges if not below[i]]
            ends = [int(i) for i in edges if below[i]]
            runs = list(zip(starts, ends, strict=False))
            windows = []
            stray = 0
            for a, b in runs:
                centre = 0.5 * (travel[a] + travel[b])
                k = int(np.argmin(np.abs(borders - centre)))
                s0, s1 = (travel[a] - borders[k]) * 100, (travel[b] - borders[k]) * 100
                if abs(s0) > 4.0 or abs(s1) > 4.0:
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
    """Readings per crossing at SPEED_MPS and 20 Hz where y < -300 and both sides on posts."""
    rng = np.random.default_rng(seed)
    step_m = SPEED_MPS / cfg.sensors.reflectance.rate_hz
    left_i = [m.name for m in cfg.robot.sensors].index("side_left")
    right_i = [m.name for m in cfg.robot.sensors].index("side_right")
    borders = crossings_m(cfg)
    rows: list[dict[str, object]] = []
    for walled in (True, False):
        maze = corridor(walled)
        space = build_space(maze)
        for north in (True, False):
            for lateral_range_cm in ((0.0, 1.0), (1.0, 2.0), (2.0, 3.0)):
                counts: list[int] = []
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
                    per_border = np.zeros(len(borders), dtype=int)
                    for k, t in enumerate(travel):
                        pose = pose_at(float(t), lateral_m, north)
                        td = sensors.read(space, pose, k * 0.05, rng).td_us
                        y = mag.read(pose, rng)[1]
                        if (
                            y < Y_THRESHOLD_UT
                            and td[left_i] <= POST_LEFT_US
                            and td[right_i] <= POST_RIGHT_US
                        ):
                            nearest = int(np.argmin(np.abs(borders - t)))
                            if abs(t - borders[nearest]) <= 0.04:
                                per_border[nearest] += 1
                            else:
                                stray += 1
                    counts += per_border.tolist()
                c = np.array(counts)
                rows.append(
                    {
                        "side_partitions": walled,
                        "direction": "north" if north else "south",
                        "lateral_cm": list(lateral_range_cm),
                        "crossings": len(c),
                        "readings_min": int(c.min()),
                        "readings_mean": float(c.mean()),
                        "at_least_1": float(np.mean(c >= 1)),
                        "at_least_2": float(np.mean(c >= 2)),
                        "stray_detections": stray,
                    }
                )
    return rows


def evidence(passes: int, seed: int) -> dict[str, object]:
    cfg = compose(["lighting=standard"])
    return {
        "speed_mps": SPEED_MPS,
        "magnetometer_x_m": cfg.robot.magnetometer_x_m,
        "side_sensor_x_m": side_sensor_x_m(cfg),
        "dip_windows": dip_windows(cfg, seed),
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
    print(f"border detections per crossing at {SPEED_MPS} m/s, 20 Hz:")
    for r in ev["detections"]:  # type: ignore[attr-defined]
        print(f"  {r}")
    args.out.write_text(json.dumps(ev, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
