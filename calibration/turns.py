"""Evidence that Table 2's spot turns turn what Table 1 says, in closed loop.

The robot starts at the centre of the middle cell of an open 3 x 4 maze's bottom row facing
north, and runs the plan (keep direction, ACTION, stop): it leaves the cell, detects the
border, drives the entrance's 15 pulses to the next centre (where the main loop cuts its
wheels), settles, and turns by Table 2's pulses. The turn is measured from the true heading
when the turn's wheels start to when its exit starts, so it includes the coasting and both
settling waits, and the robot starts it from where a real entrance leaves it (the discs'
phase included).

    python calibration/turns.py [--seeds N]

prints the error of each turn (degrees, positive = turned too far) and where the robot
stood when it began (cm past the cell centre), and writes calibration/turns.json.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from table3 import compose

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.geometry import CELL_M, Heading
from mazebot_lab.link.messages import Plan
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.actions import Action
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.sim.simulator import Simulator

HERE = Path(__file__).resolve().parent
# Table 1's turns and the angle each turns the robot (counter-clockwise)
TURNS = {
    Action.LEFT: ("quarter (turn left)", math.pi / 2),
    Action.BACK: ("half (turn back)", math.pi),
}
MAX_TICKS = 400  # 20 s: one cell, a turn and the next cell take about 6


def one_turn(cfg: RunConfig, action: Action, seed: int) -> tuple[float, float] | None:
    """(turn error in degrees, along-track offset from the centre in cm) or None when the
    run did not reach the turn's exit."""
    maze = Maze.empty(3, 4)
    sim = Simulator(maze, cfg, np.random.default_rng(seed))
    frame = sim.reset((1, 0), Heading.N)
    controller = OnboardController(params_from_config(cfg))
    inbox = [Plan(1, (int(Action.KEEP), int(action), int(Action.STOP)))]
    start: tuple[float, float] | None = None
    for _ in range(MAX_TICKS):
        out = controller.step(frame, inbox)
        inbox = []
        turning = out.operation == "change_orientation" and out.action_index == 1
        if turning and start is None and (out.command.duty_left or out.command.duty_right):
            pose = sim.truth()
            start = (pose.theta_rad, (pose.y_m - 1.5 * CELL_M) * 100)
        if out.operation == "exit_cell" and start is not None:
            turned = math.remainder(sim.truth().theta_rad - start[0], math.tau)
            if action == Action.BACK:  # a half turn: +-pi are the same heading, measure from pi
                turned = math.remainder(turned - math.pi, math.tau) + math.pi
            return math.degrees(turned - TURNS[action][1]), start[1]
        frame = sim.step_control(out.command)
    return None


def evidence(seeds: int) -> dict[str, object]:
    cfg = compose(["lighting=standard"])
    rows: dict[str, object] = {}
    for action, (name, _) in TURNS.items():
        results = [r for seed in range(seeds) if (r := one_turn(cfg, action, seed))]
        errors = np.array([r[0] for r in results])
        along = np.array([r[1] for r in results])
        rows[name] = {
            "runs": seeds,
            "measured": len(results),
            "error_mean_deg": round(float(errors.mean()), 2),
            "error_sd_deg": round(float(errors.std()), 2),
            "error_range_deg": [round(float(errors.min()), 2), round(float(errors.max()), 2)],
            "start_along_mean_cm": round(float(along.mean()), 2),
            "start_along_sd_cm": round(float(along.std()), 2),
        }
    return {
        "wheel_track_m": cfg.robot.wheel_track_m,
        "coast_time_constant_s": cfg.robot.motors.coast_time_constant_s,
        "turns": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=60, help="runs per turn")
    parser.add_argument("--out", type=Path, default=HERE / "turns.json")
    args = parser.parse_args()
    ev = evidence(args.seeds)
    for name, row in ev["turns"].items():  # type: ignore[attr-defined]
        print(f"{name}: {row}")
    args.out.write_text(json.dumps(ev, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
