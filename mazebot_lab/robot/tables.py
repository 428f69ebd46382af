"""The paper's control tables (Tables 2, 4 and 5) and thresholds, validated and typed.

``ControlTables.from_config`` checks what composition cannot: the tables' shapes, that the
bins cover 0..2000 us, the duties and pulses inside the lists, the border's thresholds. The
scalar ranges and the choices are the config's own (mazebot_lab/config/ranges.py and the
schema's Enums), checked whenever a config is built, from the command line or from a log.
The app calls it at startup (dry runs too), so a broken table fails before anything moves.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, TypeGuard

import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import BorderConfig, ControllerConfig, Implementation
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.actions import ACTION_CODES, Action, Decision

TD_MAX_US = 2000  # QTR RC timeout: the reflective sensors read 0..2000 us
DUTY_MAX = 255  # 8-bit PWM on pins 9 and 10
FLUX_RANGE_UT = 800.0  # HMC5883L range in the paper's units
IMPLEMENTATIONS = tuple(i.value for i in Implementation)  # python, firmware


@dataclass(frozen=True, slots=True)
class SpotTurnSetting:
    """Table 2 for one action: (left, right) duty 0..255, rd 1/0, pulses ne to count."""

    action: int
    duty: tuple[int, int]
    dir: tuple[int, int]
    pulses: tuple[int, int]


@dataclass(frozen=True, slots=True)
class BorderThresholds:
    """Section 6.3: a border shows as y below the threshold while both side sensors see posts."""

    y_threshold_uT: float
    post_left_us: tuple[int, int]  # inclusive td interval for a post on the left
    post_right_us: tuple[int, int]


@dataclass(frozen=True, slots=True)
class ControlTables:
    """Everything the onboard controller reads from its config, checked once."""

    spot_turns: tuple[SpotTurnSetting, ...]  # indexed by action code 0..4
    td_left_bins_us: tuple[tuple[int, int], ...]  # Table 4 rows, inclusive
    td_right_bins_us: tuple[tuple[int, int], ...]  # Table 4 columns, inclusive
    decisions: tuple[tuple[Decision, ...], ...]  # [tdL bin][tdR bin]
    duty: Mapping[Decision, tuple[int, int]]  # Table 5: (DL, DR)
    forward_dir: tuple[int, int]
    front_stop_us: int  # either front td below this: full stop
    entrance_pulses: int  # ne of 'entrance to adjacent cell'
    plan_request_body_fraction: float  # ask for updates once this much body is in the new cell
    detection_lead_m: float  # at detection the side sensors are at most this short of the border
    border: BorderThresholds
    turn_settle_ticks: int  # around a spot turn, wait up to this many ticks for the wheels to stop
    turn_settle_quiet_ticks: int  # ... taken as stopped after this many ticks without a pulse
    hold_at_borders: bool  # keep direction while y shows a landmark (the side sensors see posts)
    hold_below_uT: float  # ... that is, while y is below this
    heading_from_posts: bool  # turn back by the yaw the two posts' readings show at a border
    correction_deg_per_tick: float  # the heading one TL or TR tick turns the robot
    heading_baseline_m: float  # travel between the two posts' readings = this * tan(yaw)
    max_correction_ticks: int

    @classmethod
    def from_config(cls, controller: ControllerConfig) -> ControlTables:
        """Validate ``controller``'s tables and build them; ConfigError names the bad value."""
        linear = controller.linear
        left_bins = _bins("controller.linear.td_left_bins_us", linear.td_left_bins_us)
        right_bins = _bins("controller.linear.td_right_bins_us", linear.td_right_bins_us)
        duty = _duty_table(linear.duty)
        decisions = _decision_table(linear.table, len(left_bins), len(right_bins), duty)
        return cls(
            spot_turns=_spot_turns(controller),
            td_left_bins_us=left_bins,
            td_right_bins_us=right_bins,
            decisions=decisions,
            duty=MappingProxyType(duty),
            forward_dir=_dir_pair("controller.forward_dir", controller.forward_dir),
            front_stop_us=int(controller.front_stop_us),
            entrance_pulses=int(controller.entrance_pulses),
            plan_request_body_fraction=float(controller.plan_request_body_fraction),
            detection_lead_m=float(controller.detection_lead_m),
            border=_border(controller.border),
            turn_settle_ticks=int(controller.turn_settle_ticks),
            turn_settle_quiet_ticks=int(controller.turn_settle_quiet_ticks),
            hold_at_borders=bool(controller.hold_at_borders),
            hold_below_uT=_hold_threshold(controller.hold_below_uT),
            heading_from_posts=bool(controller.heading_from_posts),
            correction_deg_per_tick=float(controller.correction_deg_per_tick),
            heading_baseline_m=float(controller.heading_baseline_m),
            max_correction_ticks=int(controller.max_correction_ticks),
        )

    def lookup(self, td_left_us: int, td_right_us: int) -> Decision:
        """Table 4: the control action for the side sensors' readings (us)."""
        return self.decisions[_bin_index(self.td_left_bins_us, td_left_us)][
            _bin_index(self.td_right_bins_us, td_right_us)
        ]

    def lookup_many(
        self, td_left_us: npt.ArrayLike, td_right_us: npt.ArrayLike
    ) -> npt.NDArray[np.str_]:
        """Table 4 over arrays of readings (for analysis); the decisions' names, e.g. 'KD'."""
        rows = _bin_indices(self.td_left_bins_us, td_left_us)
        cols = _bin_indices(self.td_right_bins_us, td_right_us)
        names = np.array([[d.value for d in row] for row in self.decisions])
        result: npt.NDArray[np.str_] = names[rows, cols]
        return result


def _bin_index(bins: tuple[tuple[int, int], ...], td_us: int) -> int:
    # A reading past the timeout (2000 us) belongs to the far bin, below 0 to the near one.
    for i, (_, high) in enumerate(bins):
        if td_us <= high:
            return i
    return len(bins) - 1


def _bin_indices(bins: tuple[tuple[int, int], ...], td_us: npt.ArrayLike) -> npt.NDArray[np.intp]:
    highs = np.array([high for _, high in bins])
    index: npt.NDArray[np.intp] = np.minimum(
        np.searchsorted(highs, np.asarray(td_us), side="left"), len(bins) - 1
    )
    return index


def _is_int(value: object) -> TypeGuard[int | np.integer[Any]]:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _int_in(name: str, value: object, low: int, high: int | None) -> int:
    if not _is_int(value):
        raise ConfigError(f"{name} {value!r} must be an integer")
    number = int(value)
    if number < low or (high is not None and number > high):
        bounds = f"{low}..{'' if high is None else high}"
        raise ConfigError(f"{name} {number} is out of range {bounds}")
    return number


def _pair(name: str, value: object) -> tuple[object, object]:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 2:
        raise ConfigError(f"{name} {value!r} must be a pair [left, right]")
    return value[0], value[1]


def _dir_pair(name: str, value: object) -> tuple[int, int]:
    left, right = _pair(name, value)
    return _rd(f"{name} left", left), _rd(f"{name} right", right)


def _rd(name: str, value: object) -> int:
    if not _is_int(value) or value not in (0, 1):
        raise ConfigError(f"{name} rd {value!r} must be 0 (backward) or 1 (forward)")
    return int(value)


def _duty_pair(name: str, value: object) -> tuple[int, int]:
    left, right = _pair(name, value)
    return (
        _int_in(f"{name} left duty", left, 0, DUTY_MAX),
        _int_in(f"{name} right duty", right, 0, DUTY_MAX),
    )


def _spot_turns(controller: ControllerConfig) -> tuple[SpotTurnSetting, ...]:
    by_action: dict[int, SpotTurnSetting] = {}
    for i, turn in enumerate(controller.spot_turns):
        name = f"controller.spot_turns[{i}]"
        action = turn.action
        if not _is_int(action) or action not in ACTION_CODES:
            raise ConfigError(f"{name}.action {action!r} is not an action code 0..4")
        if action in by_action:
            raise ConfigError(f"{name}.action {action} appears twice in Table 2")
        left_pulses, right_pulses = _pair(f"{name}.pulses", turn.pulses)
        by_action[action] = SpotTurnSetting(
            action=action,
            duty=_duty_pair(f"{name}.duty", turn.duty),
            dir=_dir_pair(f"{name}.dir", turn.dir),
            pulses=(
                _int_in(f"{name}.pulses left", left_pulses, 0, None),
                _int_in(f"{name}.pulses right", right_pulses, 0, None),
            ),
        )
    missing = [code for code in ACTION_CODES if code not in by_action]
    if missing:
        raise ConfigError(f"controller.spot_turns has no entry for action {missing} (Table 2)")
    if by_action[Action.STOP].pulses != (0, 0):
        raise ConfigError(
            f"controller.spot_turns action 4 (stop) pulses {list(by_action[Action.STOP].pulses)} "
            "must be [0, 0]: the robot does not turn on 'stop'"
        )
    return tuple(by_action[code] for code in ACTION_CODES)


def _bins(name: str, bins: object) -> tuple[tuple[int, int], ...]:
    """Inclusive integer bins covering 0..2000 with no gap and no overlap."""
    if not isinstance(bins, Sequence) or isinstance(bins, str) or not bins:
        raise ConfigError(f"{name} {bins!r} must be a non-empty list of [low, high] bins")
    result: list[tuple[int, int]] = []
    expected_low = 0
    for i, item in enumerate(bins):
        low_raw, high_raw = _pair(f"{name}[{i}]", item)
        if not _is_int(low_raw) or not _is_int(high_raw):
            raise ConfigError(f"{name}[{i}] {list(item)} must hold integers (us)")
        low, high = int(low_raw), int(high_raw)
        if low > high:
            raise ConfigError(f"{name}[{i}] [{low}, {high}] has low > high")
        if low != expected_low:
            what = "a gap" if low > expected_low else "an overlap"
            raise ConfigError(
                f"{name}[{i}] [{low}, {high}] leaves {what}: it must start at {expected_low}"
                + ("" if i == 0 else f" (bin {i - 1} ends at {expected_low - 1})")
            )
        result.append((low, high))
        expected_low = high + 1
    if expected_low - 1 != TD_MAX_US:
        raise ConfigError(
            f"{name} ends at {expected_low - 1}: the last bin must end at {TD_MAX_US} us"
        )
    return tuple(result)


def _duty_table(duty: Mapping[str, object]) -> dict[Decision, tuple[int, int]]:
    names = [d.value for d in Decision]
    result: dict[Decision, tuple[int, int]] = {}
    for key, value in duty.items():
        if key not in names:
            raise ConfigError(
                f"controller.linear.duty key {key!r} is not a control action ({', '.join(names)})"
            )
        result[Decision(key)] = _duty_pair(f"controller.linear.duty.{key}", value)
    return result


def _decision_table(
    table: object, rows: int, cols: int, duty: Mapping[Decision, tuple[int, int]]
) -> tuple[tuple[Decision, ...], ...]:
    name = "controller.linear.table"
    if not isinstance(table, Sequence) or len(table) != rows:
        got = len(table) if isinstance(table, Sequence) else table
        raise ConfigError(f"{name} has {got} rows; it needs one per tdL bin ({rows})")
    result: list[tuple[Decision, ...]] = []
    for i, row in enumerate(table):
        if not isinstance(row, Sequence) or isinstance(row, str) or len(row) != cols:
            raise ConfigError(f"{name}[{i}] {row!r} needs one entry per tdR bin ({cols})")
        decisions: list[Decision] = []
        for j, entry in enumerate(row):
            if entry not in {d.value for d in duty}:
                raise ConfigError(
                    f"{name}[{i}][{j}] {entry!r} is not a key of Table 5 "
                    f"(controller.linear.duty: {', '.join(d.value for d in duty)})"
                )
            decisions.append(Decision(entry))
        result.append(tuple(decisions))
    return tuple(result)


def _td_interval(name: str, value: object) -> tuple[int, int]:
    low, high = _pair(name, value)
    low_us = _int_in(f"{name} low", low, 0, TD_MAX_US)
    high_us = _int_in(f"{name} high", high, 0, TD_MAX_US)
    if low_us > high_us:
        raise ConfigError(f"{name} [{low_us}, {high_us}] has low > high")
    return low_us, high_us


def _border(border: BorderConfig) -> BorderThresholds:
    y = border.y_threshold_uT
    if not -FLUX_RANGE_UT < y < FLUX_RANGE_UT:
        raise ConfigError(
            f"controller.border.y_threshold_uT {y} is outside the magnetometer's range "
            f"(-{FLUX_RANGE_UT:g}, {FLUX_RANGE_UT:g})"
        )
    return BorderThresholds(
        y_threshold_uT=float(y),
        post_left_us=_td_interval("controller.border.post_left_us", border.post_left_us),
        post_right_us=_td_interval("controller.border.post_right_us", border.post_right_us),
    )


def _hold_threshold(value: object) -> float:
    """controller.hold_below_uT: a flux inside the magnetometer's range, below zero."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"controller.hold_below_uT {value!r} must be a number (uT)")
    if not -FLUX_RANGE_UT < value < 0:
        raise ConfigError(
            f"controller.hold_below_uT {value} must be between -{FLUX_RANGE_UT:g} and 0 uT"
        )
    return float(value)
