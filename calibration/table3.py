"""Evidence that the reflective-sensor model holds the paper's Table 3, its front-stop rule
and its sunlight failure, at the geometric positions the paper names.

    python calibration/table3.py [--samples N] [--seed S]

prints the tables and writes calibration/table3.json.

Every model value, Table 3 itself (sensors.table3), the front-stop threshold and the
partition thickness come from the composed config (conf/).

Positions (side sensors looking at the middle of a partition, heading along the corridor
within +-1.7 degrees, a new robot, i.e. new sensor gains, for every sample):
RL: left gap uniform from 0.5 cm to 0.5 cm short of Table 3's close gap (2.5 cm: [0.5, 2.0]
cm); RC: the body within 1 cm of the corridor's middle (both gaps in [2.9, 4.9] cm with the
shipped robot and kit, so >= 2.5 cm); RR: RL mirrored.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pymunk

from mazebot_lab.config.compose import compose_run
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze
from mazebot_lab.report.table3 import POSITIONS, table3_intervals
from mazebot_lab.sim.reflectance import ReflectanceArray
from mazebot_lab.sim.world import build_space

HERE = Path(__file__).resolve().parent


def compose(overrides: list[str]) -> RunConfig:
    """The run config for these overrides, as the command line would build it."""
    return compose_run(overrides)


def space_of(maze: Maze, cfg: RunConfig) -> pymunk.Space:
    """The simulated world of ``maze`` with the config's partitions."""
    return build_space(maze, cfg.maze.partition_thickness_m)


def corridor_m(cfg: RunConfig) -> float:
    """Between the partition faces of a corridor."""
    return CELL_M - cfg.maze.partition_thickness_m


def side_maze(left: bool, right: bool) -> Maze:
    """A closed 3 x 3 maze; the middle cell (1, 1) has partitions west/east as asked.

    Facing north in it, an absent side partition opens onto a neighbouring cell whose
    far (outer) partition is about 22 cm away.
    """
    maze = Maze.empty(3, 3)
    v = maze.v_walls.copy()
    v[1, 1] = left
    v[1, 2] = right
    return maze.with_walls(maze.h_walls.copy(), v)


def position_pose(position: str, cfg: RunConfig, rng: np.random.Generator) -> Pose:
    """A robot pose in cell (1, 1) facing north at a Table 3 position."""
    half_body = cfg.robot.body_width_m / 2
    side_x = max(abs(m.x_m) for m in cfg.robot.sensors if abs(m.y_m) >= half_body - 1e-9)
    wall_face_west = CELL_M + cfg.maze.partition_thickness_m / 2
    free_m = corridor_m(cfg) - 2 * half_body  # both gaps together
    close_m = cfg.sensors.table3.close_gap_m
    if position == "RL":
        left_gap = rng.uniform(0.005, close_m - 0.005)
    elif position == "RR":
        left_gap = free_m - rng.uniform(0.005, close_m - 0.005)
    elif position == "RC":
        left_gap = free_m / 2 + rng.uniform(-0.010, 0.010)
    else:
        raise ValueError(f"position {position!r} is not one of {POSITIONS}")
    x = wall_face_west + left_gap + half_body
    y = 1.5 * CELL_M - side_x + rng.uniform(-0.010, 0.010)
    return Pose(x, y, math.pi / 2 + rng.uniform(-0.03, 0.03))


def _sensor_index(cfg: RunConfig, name: str) -> int:
    names = [m.name for m in cfg.robot.sensors]
    if name not in names:
        raise ValueError(f"robot has no sensor {name!r} (has {names})")
    return names.index(name)


def table3(cfg: RunConfig, samples: int, seed: int) -> list[dict[str, object]]:
    """Per Table 3 cell: the fraction of readings inside the paper's interval."""
    rng = np.random.default_rng(seed)
    left_i, right_i = _sensor_index(cfg, "side_left"), _sensor_index(cfg, "side_right")
    rows: list[dict[str, object]] = []
    for (p_left, p_right), by_position in table3_intervals(cfg.sensors.table3).items():
        space = space_of(side_maze(bool(p_left), bool(p_right)), cfg)
        for position in POSITIONS:
            (l_lo, l_hi), (r_lo, r_hi) = by_position[position]
            td_left, td_right = [], []
            for k in range(samples):
                sensors = ReflectanceArray(
                    cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng
                )
                reading = sensors.read(space, position_pose(position, cfg, rng), k * 0.05, rng)
                td_left.append(reading.td_us[left_i])
                td_right.append(reading.td_us[right_i])
            tl, tr = np.array(td_left), np.array(td_right)
            rows.append(
                {
                    "pL": p_left,
                    "pR": p_right,
                    "position": position,
                    "tdL_interval": [l_lo, l_hi],
                    "tdR_interval": [r_lo, r_hi],
                    "tdL_inside": float(np.mean((tl >= l_lo) & (tl <= l_hi))),
                    "tdR_inside": float(np.mean((tr >= r_lo) & (tr <= r_hi))),
                    "tdL_median_us": float(np.median(tl)),
                    "tdR_median_us": float(np.median(tr)),
                }
            )
    return rows


def front_at_cell_centre(cfg: RunConfig, samples: int, seed: int) -> dict[str, float]:
    """Front sensors at a cell centre facing a partition (the robot turns there)."""
    rng = np.random.default_rng(seed)
    space = space_of(Maze.empty(1, 1), cfg)
    fl, fr = _sensor_index(cfg, "front_left"), _sensor_index(cfg, "front_right")
    readings = []
    for k in range(samples):
        sensors = ReflectanceArray(cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng)
        pose = Pose(0.5 * CELL_M, 0.5 * CELL_M, math.pi / 2 + rng.uniform(-0.03, 0.03))
        r = sensors.read(space, pose, k * 0.05, rng)
        readings += [r.td_us[fl], r.td_us[fr]]
    td = np.array(readings)
    return {
        "front_min_us": float(td.min()),
        "front_median_us": float(np.median(td)),
        "above_stop_fraction": float(np.mean(td >= cfg.controller.front_stop_us)),
    }


def open_space_front(
    cfg: RunConfig, samples: int, seed: int, facing_rad: float
) -> dict[str, float]:
    """Front sensors in the middle of a large empty maze, looking ``facing_rad``: their
    median and the share of readings in which either one is below the stop threshold (the
    robot stops on either)."""
    rng = np.random.default_rng(seed)
    space = space_of(Maze.empty(7, 7), cfg)
    fl, fr = _sensor_index(cfg, "front_left"), _sensor_index(cfg, "front_right")
    readings = []
    for k in range(samples):
        sensors = ReflectanceArray(cfg.robot.sensors, cfg.sensors.reflectance, cfg.lighting, rng)
        r = sensors.read(space, Pose(3.5 * CELL_M, 3.5 * CELL_M, facing_rad), k * 0.05, rng)
        readings.append([r.td_us[fl], r.td_us[fr]])
    td = np.array(readings)
    return {
        "front_median_us": float(np.median(td)),
        "stop_fraction": float(np.mean(td.min(axis=1) < cfg.controller.front_stop_us)),
    }


def lighting_comparison(cfg: RunConfig, samples: int, seed: int) -> list[dict[str, object]]:
    """Side sensors at RC between two partitions, under each profile, on and on_and_off."""
    rows: list[dict[str, object]] = []
    space = space_of(side_maze(True, True), cfg)
    left_i, right_i = _sensor_index(cfg, "side_left"), _sensor_index(cfg, "side_right")
    for lighting in ("dark", "standard", "office", "sunlight"):
        for mode in ("on", "on_and_off"):
            run = compose([f"lighting={lighting}", f"sensors.reflectance.mode={mode}"])
            rng = np.random.default_rng(seed)
            values = []
            for k in range(samples):
                sensors = ReflectanceArray(
                    run.robot.sensors, run.sensors.reflectance, run.lighting, rng
                )
                pose = position_pose("RC", run, rng)._replace(x_m=1.5 * CELL_M)
                r = sensors.read(space, pose, k * 0.05 + rng.uniform(0, 0.01), rng)
                values += [r.td_us[left_i], r.td_us[right_i]]
            td = np.array(values)
            rows.append(
                {
                    "lighting": lighting,
                    "mode": mode,
                    "side_median_us": float(np.median(td)),
                    "side_p05_us": float(np.percentile(td, 5)),
                    "side_p95_us": float(np.percentile(td, 95)),
                }
            )
    return rows


def evidence(samples: int, seed: int) -> dict[str, object]:
    standard = compose(["lighting=standard"])
    sunlight = compose(["lighting=sunlight"])
    sunlight_comp = compose(["lighting=sunlight", "sensors.reflectance.mode=on_and_off"])
    window = sunlight.lighting.window_azimuth_rad or 0.0
    return {
        "samples_per_position": samples,
        "seed": seed,
        "table3_standard": table3(standard, samples, seed),
        "front_at_cell_centre_standard": front_at_cell_centre(standard, samples, seed),
        "open_space_front_sunlight_facing_window": open_space_front(
            sunlight, samples, seed, window
        ),
        "open_space_front_sunlight_facing_away": open_space_front(
            sunlight, samples, seed, window + math.pi
        ),
        "open_space_front_sunlight_on_and_off_facing_window": open_space_front(
            sunlight_comp, samples, seed, window
        ),
        "side_rc_by_lighting": lighting_comparison(standard, samples, seed),
    }


def print_evidence(ev: dict[str, object]) -> None:
    print(f"Table 3 under standard lighting, {ev['samples_per_position']} samples per position")
    print("pL pR pos  tdL interval  inside  median | tdR interval  inside  median")
    rows = ev["table3_standard"]
    assert isinstance(rows, list)
    for r in rows:
        print(
            f" {r['pL']}  {r['pR']}  {r['position']}  {r['tdL_interval']!s:>12}  "
            f"{r['tdL_inside']:6.3f}  {r['tdL_median_us']:6.0f} | {r['tdR_interval']!s:>12}  "
            f"{r['tdR_inside']:6.3f}  {r['tdR_median_us']:6.0f}"
        )
    for key in (
        "front_at_cell_centre_standard",
        "open_space_front_sunlight_facing_window",
        "open_space_front_sunlight_facing_away",
        "open_space_front_sunlight_on_and_off_facing_window",
    ):
        print(f"{key}: {ev[key]}")
    print("side sensors at RC between two partitions (us):")
    comparison = ev["side_rc_by_lighting"]
    assert isinstance(comparison, list)
    for r in comparison:
        print(
            f"  {r['lighting']:>9} {r['mode']:>10}: median {r['side_median_us']:6.1f}  "
            f"5-95 % [{r['side_p05_us']:.0f}, {r['side_p95_us']:.0f}]"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000, help="readings per position")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=HERE / "table3.json")
    args = parser.parse_args()
    ev = evidence(args.samples, args.seed)
    print_evidence(ev)
    args.out.write_text(json.dumps(ev, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
