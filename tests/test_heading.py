"""Heading from the posts (controller=yaw_tolerant): the gap between the two posts'
readings at a border is the yaw, and the robot turns it back with Table 5's TL or TR."""

from __future__ import annotations

import dataclasses
import math

import pytest
from test_tables import paper_run_config, paper_tables

from mazebot_lab.errors import ConfigError
from mazebot_lab.firmware.params import controller_params, correction_q8, pulse_length_m
from mazebot_lab.firmware.select import build_controller
from mazebot_lab.link.messages import Plan
from mazebot_lab.robot.frames import SensorFrame
from mazebot_lab.robot.supervisor import TickOutput

CFG = paper_run_config()
OPEN_US = 1000  # no partition in sight: Table 4 keeps direction
POST_US = 10


def drive_past_posts(
    left_first_by: int, heading_from_posts: bool = True, implementation: str = "python"
) -> list[TickOutput]:
    """Exit a cell, cross a border whose posts the sensors see ``left_first_by`` ticks
    apart (negative: the right post first), and enter the next cell."""
    tables = dataclasses.replace(paper_tables(), heading_from_posts=heading_from_posts)
    robot = build_controller(controller_params(tables, CFG.localization, CFG.robot), implementation)
    outputs = []
    enc = 0
    for tick in range(40):
        dip = 10 <= tick <= 16
        left_seen = dip and 12 - min(0, left_first_by) <= tick <= 15
        right_seen = dip and 12 + max(0, left_first_by) <= tick <= 15
        frame = SensorFrame(
            t_s=tick * 0.05,
            td_us=(
                2000,
                2000,
                POST_US if left_seen else OPEN_US,
                POST_US if right_seen else OPEN_US,
            ),
            mag_uT=(0.0, -350.0 if dip else 20.0, -45.0),
            enc_left=enc,
            enc_right=enc,
        )
        out = robot.step(frame, [Plan(1, (0, 0, 0, 4))] if tick == 0 else [])
        outputs.append(out)
        # a pulse a wheel a tick while driving: a gap of one tick is 2 in the pulse sum
        enc += 1 if out.command.duty_left else 0
    return outputs


def decisions_after_border(outputs: list[TickOutput]) -> list[str | None]:
    border = next(i for i, o in enumerate(outputs) if o.operation == "enter_cell")
    return [o.decision for o in outputs[border : border + 6]]


def test_the_gain_is_the_yaw_of_a_pulse_gap_over_one_ticks_turn() -> None:
    q8 = correction_q8(paper_tables(), CFG.localization, CFG.robot)
    baseline_m = CFG.controller.heading_baseline_m
    yaw_per_sum_deg = math.degrees(math.atan(pulse_length_m(CFG.robot) / 2 / baseline_m))
    assert q8 / 256 == pytest.approx(
        yaw_per_sum_deg / CFG.controller.correction_deg_per_tick, abs=0.01
    )


@pytest.mark.parametrize("implementation", ["python", "firmware"])
def test_a_robot_that_meets_its_left_post_first_turns_left_after_the_border(
    implementation: str,
) -> None:
    # 2 ticks apart: 4 in the pulse sum, 2 pulses over the posts' 172 mm, 6.6 degrees: 2 TL.
    decisions = decisions_after_border(drive_past_posts(2, implementation=implementation))
    assert decisions == ["TL", "TL", "KD", "KD", "KD", "KD"]


@pytest.mark.parametrize("implementation", ["python", "firmware"])
def test_a_robot_that_meets_its_right_post_first_turns_right(implementation: str) -> None:
    # 1 tick apart: 2 in the sum, 1 pulse, 3.3 degrees: 1 tick of TR.
    decisions = decisions_after_border(drive_past_posts(-1, implementation=implementation))
    assert decisions == ["TR", "KD", "KD", "KD", "KD", "KD"]


def test_posts_seen_together_mean_no_yaw_and_no_correction() -> None:
    assert set(decisions_after_border(drive_past_posts(0))) == {"KD"}
    assert not any(e.type == "heading_correction" for o in drive_past_posts(0) for e in o.events)


def test_the_switch_off_is_the_papers_table_4_alone() -> None:
    assert set(decisions_after_border(drive_past_posts(2, heading_from_posts=False))) == {"KD"}


def test_heading_from_posts_with_same_frame_pairing_is_refused_by_name() -> None:
    same_frame = dataclasses.replace(CFG.localization, post_pairing="same_frame")
    with pytest.raises(ConfigError, match="post_pairing=within_dip, not same_frame"):
        controller_params(paper_tables(), same_frame, CFG.robot)
