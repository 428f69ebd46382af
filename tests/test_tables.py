"""Tables 2, 4 and 5 as the controller reads them from conf/controller/paper.yaml."""

from __future__ import annotations

import copy
import re
from functools import cache

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from mazebot_lab.config.build import build_run_config, config_errors, one_line
from mazebot_lab.config.compose import compose_run
from mazebot_lab.config.schema import ControllerConfig, RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.actions import Decision
from mazebot_lab.robot.tables import ControlTables


@cache
def _paper_run_config() -> RunConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config"))


def paper_run_config() -> RunConfig:
    """The default run's config (controller=yaw_tolerant, localization=y_and_posts, robot=paper)."""
    return copy.deepcopy(_paper_run_config())


def paper_tables() -> ControlTables:
    return ControlTables.from_config(paper_run_config().controller)


# Table 4 as printed in the paper: rows tdL bins, columns tdR bins.
TD_LEFT_BINS = [(0, 38), (39, 80), (81, 150), (151, 2000)]
TD_RIGHT_BINS = [(0, 39), (40, 80), (81, 140), (141, 2000)]
TABLE_4 = [
    ["KD", "KD", "TR", "TR"],
    ["KD", "KD", "KD", "KD"],
    ["TL", "KD", "KD", "TL"],
    ["TL", "KD", "TR", "KD"],
]


def _edges(low: int, high: int) -> list[int]:
    return sorted({low, (low + high) // 2, high})


@pytest.mark.parametrize("row", range(4))
@pytest.mark.parametrize("col", range(4))
def test_table_4_for_every_bin_pair_at_its_edges(row: int, col: int) -> None:
    tables = paper_tables()
    for td_left in _edges(*TD_LEFT_BINS[row]):
        for td_right in _edges(*TD_RIGHT_BINS[col]):
            assert tables.lookup(td_left, td_right) == Decision(TABLE_4[row][col]), (
                td_left,
                td_right,
            )


@pytest.mark.parametrize(
    "td_left,td_right,decision,why",
    [
        (38, 81, "TR", "close to the left, turn right"),
        (39, 81, "KD", "in the middle by the left partition, keep direction"),
        (0, 2000, "TR", "close to the left partition, no right one: turn right"),
        (151, 141, "KD", "position unknown, keep direction"),
        (2000, 2000, "KD", "no side partitions: keep direction"),
        (81, 39, "TL", "close to the right, turn left"),
        (150, 0, "TL", "close to the right, turn left"),
        (151, 0, "TL", "close to the right partition, no left one: turn left"),
        (151, 81, "TR", "far from the right partition, no left one: turn right"),
        (60, 60, "KD", "in the middle of the cell"),
        (38, 39, "KD", "both sensors on posts: keep direction"),
    ],
)
def test_table_4_reads_like_the_paper(td_left: int, td_right: int, decision: str, why: str) -> None:
    assert paper_tables().lookup(td_left, td_right) is Decision(decision), why


def test_a_reading_past_the_timeout_counts_as_the_far_bin() -> None:
    tables = paper_tables()
    assert tables.lookup(2500, 2500) is tables.lookup(2000, 2000)
    assert tables.lookup(2500, 0) is Decision.TL


def test_the_vectorised_lookup_agrees_with_the_scalar_one() -> None:
    tables = paper_tables()
    td = np.arange(0, 2101, 7)
    left, right = np.meshgrid(td, td[::-1])
    many = tables.lookup_many(left, right)
    assert many.shape == left.shape
    for i in range(0, left.shape[0], 11):
        for j in range(left.shape[1]):
            assert many[i, j] == tables.lookup(int(left[i, j]), int(right[i, j])).value


def test_table_5_duties() -> None:
    duty = paper_tables().duty
    assert duty[Decision.KD] == (90, 90)
    assert duty[Decision.TL] == (50, 120)
    assert duty[Decision.TR] == (120, 50)


def test_table_2_is_indexed_by_action_code() -> None:
    turns = paper_tables().spot_turns
    assert [t.action for t in turns] == [0, 1, 2, 3, 4]
    assert [t.duty for t in turns] == [(0, 0), (90, 90), (90, 90), (90, 90), (0, 0)]
    assert [t.dir for t in turns] == [(1, 1), (0, 1), (1, 0), (0, 1), (1, 1)]
    assert [t.pulses for t in turns] == [(0, 0), (6, 6), (6, 6), (13, 13), (0, 0)]


def test_thresholds_of_the_paper() -> None:
    tables = paper_tables()
    assert tables.front_stop_us == 60
    assert tables.entrance_pulses == 15
    assert tables.forward_dir == (1, 1)
    assert tables.plan_request_body_fraction == 0.5
    assert tables.border.y_threshold_uT == -300
    assert tables.border.post_left_us == (0, 38)
    assert tables.border.post_right_us == (0, 39)


def _broken(edit: str) -> ControllerConfig:
    config = paper_run_config().controller
    linear = config.linear
    if edit == "gap":
        linear.td_left_bins_us[2] = [82, 150]
    elif edit == "overlap":
        linear.td_right_bins_us[1] = [39, 80]
    elif edit == "short":
        linear.td_left_bins_us[3] = [151, 1999]
    elif edit == "not_from_zero":
        linear.td_right_bins_us[0] = [1, 39]
    elif edit == "inverted":
        linear.td_left_bins_us[1] = [80, 39]
    elif edit == "duty_300":
        linear.duty["TL"] = [50, 300]
    elif edit == "unknown_decision":
        linear.table[3][0] = "TX"
    elif edit == "missing_column":
        linear.table[1] = ["KD", "KD", "KD"]
    elif edit == "spot_duty_300":
        config.spot_turns[1].duty = [300, 90]
    elif edit == "rd_2":
        config.spot_turns[2].dir = [1, 2]
    elif edit == "missing_action":
        del config.spot_turns[3]
    elif edit == "twice":
        config.spot_turns[4].action = 3
    elif edit == "negative_pulses":
        config.spot_turns[3].pulses = [13, -1]
    elif edit == "y_threshold":
        config.border.y_threshold_uT = -900.0
    elif edit == "posts":
        config.border.post_left_us = [38, 0]
    return config


@pytest.mark.parametrize(
    "edit,message",
    [
        ("gap", r"td_left_bins_us\[2\] \[82, 150\] leaves a gap: it must start at 81"),
        ("overlap", r"td_right_bins_us\[1\] \[39, 80\] leaves an overlap: it must start at 40"),
        ("short", r"td_left_bins_us ends at 1999: the last bin must end at 2000"),
        ("not_from_zero", r"td_right_bins_us\[0\] \[1, 39\] leaves a gap: it must start at 0"),
        ("inverted", r"td_left_bins_us\[1\] \[80, 39\] has low > high"),
        ("duty_300", r"linear.duty.TL right duty 300 is out of range 0..255"),
        ("unknown_decision", r"table\[3\]\[0\] 'TX' is not a key of Table 5"),
        ("missing_column", r"table\[1\] .* needs one entry per tdR bin \(4\)"),
        ("spot_duty_300", r"spot_turns\[1\].duty left duty 300 is out of range 0..255"),
        ("rd_2", r"spot_turns\[2\].dir right rd 2 must be 0 \(backward\) or 1"),
        ("missing_action", r"no entry for action \[3\]"),
        ("twice", r"spot_turns\[4\].action 3 appears twice"),
        ("negative_pulses", r"spot_turns\[3\].pulses right -1 is out of range 0.."),
        ("y_threshold", r"y_threshold_uT -900.0 is outside the magnetometer's range"),
        ("posts", r"post_left_us \[38, 0\] has low > high"),
    ],
)
def test_a_broken_table_is_refused_naming_the_bad_value(edit: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        ControlTables.from_config(_broken(edit))


@pytest.mark.parametrize(
    "override,message",
    [
        ("controller.front_stop_us=2500", r"front_stop_us=2500 is outside its range \[0, 2000\]"),
        (
            "controller.plan_request_body_fraction=1.0",
            r"fraction=1\.0 is outside its range \(0, 1\)",
        ),
        ("controller.entrance_pulses=0", r"entrance_pulses=0 is outside its range \[1, inf\)"),
        ("controller.turn_settle_quiet_ticks=0", r"quiet_ticks=0 is outside its range \[1, inf\)"),
        ("controller.implementation=avr", r"Invalid value 'avr'"),
    ],
)
def test_a_scalar_out_of_range_or_choice_is_refused_when_the_config_is_built(
    override: str, message: str
) -> None:
    # The tables leave these to the config's ranges and Enums (config/ranges.py, the schema).
    with pytest.raises((ConfigError, *config_errors())) as caught:
        compose_run([override])
    assert re.search(message, one_line(caught.value)), one_line(caught.value)


def test_the_tables_are_frozen() -> None:
    tables = paper_tables()
    with pytest.raises(AttributeError):
        tables.front_stop_us = 0  # type: ignore[misc]
    with pytest.raises(TypeError):
        tables.duty[Decision.KD] = (0, 0)  # type: ignore[index]
