"""Evidence for the heading correction's gain (controller.heading_from_posts): how far apart,
in travel, a yawed robot's two side sensors first read their border's posts.

A side sensor looks square out of the body, so its beam turns with the body. At a yaw psi
(counter-clockwise) the left beam meets the left post's face y_f from the line later by
y_f * tan(psi) and the right beam meets the right post earlier by as much, whatever the
sensors' own spacing: the gap is 2 * y_f * tan(psi), with 2 * y_f the distance between the
two posts' faces across the corridor (cell pitch less a post, 172 mm), not the 94 mm
between the sensors. This script drives the model's sensors past the border posts of an
open corridor at set yaws and lateral offsets, in 1 mm steps, and fits the baseline.

    python calibration/heading.py [--passes N] [--seed S]

prints the fit and writes calibration/heading.json.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from border import corridor, crossings_m
from table3 import compose, space_of

from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.robot.frames import ControlFrame
from mazebot_lab.robot.localization import POST_LEFT, POST_RIGHT, posts_in_frame
from mazebot_lab.sim.reflectance import ReflectanceArray

HERE = Path(__file__).resolve().parent
YAWS_DEG = (-10.0, -6.0, -3.0, 3.0, 6.0, 10.0)
LATERAL_CM = (-2.0, 0.0, 2.0)
STEP_M = 0.001


def first_post_gaps(passes: int, seed: int) -> list[dict[str, object]]:
    """Per yaw and lateral offset: the travel (m) between the first reading that sees the
    left post and the first that sees the right one, at each inner border (positive: the
    left post first)."""
    cfg = compose(["lighting=standard"])
    params = params_from_config(cfg)
    rng = np.random.default_rng(seed)
    space = space_of(corridor(False), cfg)
    borders = crossings_m(cfg)
    rows: list[dict[str, object]] = []
    for yaw_deg in YAWS_DEG:
        for lateral_cm in LATERAL_CM:
            gaps: list[float] = []
            for _ in range(passes):
                sensors = ReflectanceArray(
                    cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng
                )
                travel = np.arange(rng.uniform(0, STEP_M), borders[-1] + 0.05, STEP_M)
                first: dict[int, dict[int, float]] = {}
                for k, t in enumerate(travel):
                    pose = Pose(
                        1.5 * CELL_M + lateral_cm / 100,
                        0.5 * CELL_M + float(t),
                        math.pi / 2 + math.radians(yaw_deg),
                    )
                    td = sensors.read(space, pose, k * 0.005, rng).td_us
                    frame = ControlFrame(
                        td_us=(round(td[0]), round(td[1]), round(td[2]), round(td[3])),
                        mag_uT=(0, 0, 0),
                        enc_left=0,
                        enc_right=0,
                    )
                    seen = posts_in_frame(frame, params)
                    nearest = int(np.argmin(np.abs(borders - t)))
                    if abs(t - borders[nearest]) > 0.06:
                        continue
                    for bit in (POST_LEFT, POST_RIGHT):
                        if seen & bit:
                            first.setdefault(nearest, {}).setdefault(bit, float(t))
                for at in first.values():
                    if len(at) == 2:
                        gaps.append(at[POST_RIGHT] - at[POST_LEFT])
            rows.append(
                {
                    "yaw_deg": yaw_deg,
                    "lateral_cm": lateral_cm,
                    "borders": len(gaps),
                    "gap_mm_mean": round(1000 * float(np.mean(gaps)), 2) if gaps else None,
                    "gap_mm_sd": round(1000 * float(np.std(gaps)), 2) if gaps else None,
                }
            )
    return rows


def fit(rows: list[dict[str, object]]) -> float:
    """Least-squares baseline b in gap = -b * tan(yaw) (a left yaw meets the right post
    first: a negative gap)."""
    tan = np.array([math.tan(math.radians(float(r["yaw_deg"]))) for r in rows if r["borders"]])
    gap = np.array([float(r["gap_mm_mean"]) / 1000 for r in rows if r["borders"]])
    return float(-(tan @ gap) / (tan @ tan))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--passes", type=int, default=4, help="drives per case")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=HERE / "heading.json")
    args = parser.parse_args()
    rows = first_post_gaps(args.passes, args.seed)
    for r in rows:
        print(f"  {r}")
    cfg = compose(["lighting=standard"])
    ys = [s.y_m for s in cfg.robot.sensors if s.name.startswith("side")]
    result = {
        "fitted_baseline_m": round(fit(rows), 4),
        "controller_baseline_m": cfg.controller.heading_baseline_m,
        "side_sensor_spacing_m": round(abs(ys[0] - ys[1]), 4),
        "rows": rows,
    }
    print(
        f"fitted baseline {result['fitted_baseline_m']} m; the controller's "
        f"{result['controller_baseline_m']} m; the side sensors' spacing "
        f"{result['side_sensor_spacing_m']} m"
    )
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
