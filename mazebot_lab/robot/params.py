"""The onboard controller's parameters: one flat struct of integers.

This is ``mb_params_t`` of the firmware's control core (``firmware/core/mb_types.h``), field
for field: the Python controller and the C core are built from the same values, and
``firmware/generated/tables.h`` is this struct written out. It is derived from the composed
config outside the robot (``mazebot_lab.firmware.params``); pairs are (left, right).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

N_ACTIONS = 5  # Table 1's codes 0..4 index the Table 2 rows
MAX_BINS = 8  # Table 4: at most this many tdL (and tdR) bins on the firmware
N_DECISIONS = 3  # Table 5's rows: KD, TL, TR


class Strategy(IntEnum):
    """Border detection (section 6.3)."""

    Y_AND_POSTS = 0  # this paper: y dip and both posts
    Y_AND_Z = 1  # Skrabanek and Vodicka 2016: y dip or z rise (localization.combine=either)
    Y_AND_Z_BOTH = 2  # ... y dip and z rise in the same reading (localization.combine=both)


Pair = tuple[int, int]


@dataclass(frozen=True, slots=True)
class ControllerParams:
    """Tables 2, 4 and 5 and the thresholds; flux in whole uT, td in us, counts in pulses."""

    turn_duty: tuple[Pair, ...]  # Table 2 D (0..255) per action code
    turn_dir: tuple[Pair, ...]  # Table 2 rd (1 forward, 0 backward) per action code
    turn_pulses: tuple[Pair, ...]  # Table 2 ne per action code
    left_bin_high_us: tuple[int, ...]  # Table 4 row bins' inclusive upper ends (us)
    right_bin_high_us: tuple[int, ...]  # Table 4 column bins' inclusive upper ends (us)
    decision: tuple[tuple[int, ...], ...]  # Table 4 [row][column] as Decision codes
    linear_duty: tuple[Pair, ...]  # Table 5 (DL, DR) per Decision code
    forward_dir: Pair
    front_stop_us: int  # either front td below this: full stop
    entrance_pulses: int  # ne of 'entrance to adjacent cell' (mean of both wheels)
    plan_request_pulses: int  # mean pulses past the border before asking for plan updates
    y_below_uT: int  # a landmark: y < this (section 6.3's -300)
    post_left_us: Pair  # inclusive td interval of a post on the left
    post_right_us: Pair
    strategy: int  # a Strategy
    within_dip: int  # 1: y_and_posts pairs posts seen in different readings of one dip
    at_midpoint: int  # 1: the entrance counts from midway between the two posts' readings
    z_above_uT: int  # y_and_z: a landmark also when z > this
    min_pulses_between_borders: int  # mean pulses since the exit began before a border counts
    turn_settle_ticks: int  # around a spot turn, wait at most this many ticks ...
    turn_settle_quiet_ticks: int  # ... for this many ticks in a row without a new pulse
    hold_at_borders: int  # 1: keep direction while y < hold_below_uT
    hold_below_uT: int
    # Heading from the posts: TL/TR ticks per unit of the pulse-sum gap between the two
    # posts' readings at a border, in 1/256 (0: off), and the most ticks one border asks for.
    correction_q8: int
    max_correction_ticks: int
