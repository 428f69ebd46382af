"""Cell-border detection (section 6.3): when the robot's front is crossing a border.

Two strategies, chosen by name (``localization.strategy``):

- ``y_and_posts`` (this paper): the magnetometer's y axis below the threshold while both
  side sensors see the border's posts (near-zero td). ``post_pairing`` says how strictly
  "simultaneous" is read: ``same_frame``, both posts and the dip in one 20 Hz reading; or
  ``within_dip`` (default), each post seen while y is below the threshold, not
  necessarily in the same reading as the other one. A robot that crosses the border at a
  yaw psi passes its two posts w sin(psi) apart (w = 94 mm: 1.6 cm at 10 degrees), and a
  post glints for only about 3 cm of travel, so ``same_frame`` misses borders that the
  dip (about 4 cm long) still brackets.
- ``y_and_z`` (Skrabanek and Vodicka 2016): the y and z axes, no reflective sensors.
  ``combine`` says how the two axes are read together: ``either`` (default), one axis
  past its threshold confirms a landmark; ``both``, the two in the same reading. This paper
  says only that the earlier system used them "simultaneously" and that the z axis showed
  signals "in a large distance from the landmarks"; such signals can only cause false
  borders if z alone suffices, so ``either`` is the reading that shows the reported
  failure, and ``both`` the stricter alternative. The z axis picks up the maze's metal
  parts far from any landmark, which is why the paper dropped it.

A debounce ignores any detection until the robot has driven ``min_pulses_between_borders``
(the mean of both wheels) since the exit began, so a border just crossed is not seen twice.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from mazebot_lab.config.schema import LocalizationConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.tables import FLUX_RANGE_UT, BorderThresholds
from mazebot_lab.sim.frames import SensorFrame

_SIDE_LEFT, _SIDE_RIGHT = 2, 3  # indices into SensorFrame.td_us
_Y, _Z = 1, 2  # indices into SensorFrame.mag_uT


@dataclass(frozen=True, slots=True)
class BorderSignal:
    """The thresholds a strategy compares one frame against."""

    y_threshold_uT: float  # a landmark pulls y below this
    z_threshold_uT: float  # y_and_z: a landmark pushes z above this
    post_left_us: tuple[int, int]  # inclusive td interval of a post on the left
    post_right_us: tuple[int, int]


# Which posts a y_and_posts detector has seen during the current dip (bit 0 left, 1 right).
POST_LEFT, POST_RIGHT = 1, 2
BOTH_POSTS = POST_LEFT | POST_RIGHT
POST_PAIRINGS = ("same_frame", "within_dip")
BORDER_AT = ("detection", "midpoint")


def posts_in_frame(frame: SensorFrame, signal: BorderSignal) -> int:
    """The posts the side sensors see in this reading, as POST_LEFT | POST_RIGHT bits."""
    td_left, td_right = frame.td_us[_SIDE_LEFT], frame.td_us[_SIDE_RIGHT]
    seen = 0
    if signal.post_left_us[0] <= td_left <= signal.post_left_us[1]:
        seen |= POST_LEFT
    if signal.post_right_us[0] <= td_right <= signal.post_right_us[1]:
        seen |= POST_RIGHT
    return seen


def y_and_posts(frame: SensorFrame, signal: BorderSignal, seen: int) -> tuple[bool, int]:
    """This paper: y below the threshold while the side sensors see both posts.

    ``seen`` is what was seen earlier in the current dip (0 with same_frame pairing).
    """
    if frame.mag_uT[_Y] >= signal.y_threshold_uT:
        return False, 0
    seen |= posts_in_frame(frame, signal)
    return seen == BOTH_POSTS, seen


def y_or_z(frame: SensorFrame, signal: BorderSignal, seen: int) -> tuple[bool, int]:
    """The 2016 system, combine=either: one magnetometer axis confirms a landmark."""
    hit = frame.mag_uT[_Y] < signal.y_threshold_uT or frame.mag_uT[_Z] > signal.z_threshold_uT
    return hit, 0


def y_and_z(frame: SensorFrame, signal: BorderSignal, seen: int) -> tuple[bool, int]:
    """The 2016 system, combine=both: both magnetometer axes in the same reading."""
    hit = frame.mag_uT[_Y] < signal.y_threshold_uT and frame.mag_uT[_Z] > signal.z_threshold_uT
    return hit, 0


Strategy = Callable[[SensorFrame, BorderSignal, int], tuple[bool, int]]
# (localization.strategy, localization.combine) -> the per-reading check; combine is read
# by y_and_z only
STRATEGIES: dict[tuple[str, str], Strategy] = {
    ("y_and_posts", "either"): y_and_posts,
    ("y_and_posts", "both"): y_and_posts,
    ("y_and_z", "either"): y_or_z,
    ("y_and_z", "both"): y_and_z,
}
COMBINE = ("either", "both")


@dataclass(frozen=True, slots=True)
class BorderDetector:
    """A strategy, its thresholds and the debounce, ready for the per-tick check."""

    strategy: Strategy
    signal: BorderSignal
    min_pulses: int  # mean wheel pulses since the exit began before a border may be seen
    within_dip: bool = True  # y_and_posts: the two posts may be seen in different readings
    # The entrance counts from halfway between the first post's reading and the detection.
    at_midpoint: bool = False

    @classmethod
    def from_config(
        cls, border: BorderThresholds, localization: LocalizationConfig
    ) -> BorderDetector:
        if localization.combine not in COMBINE:
            raise ConfigError(
                f"localization.combine {localization.combine!r} is not one of {', '.join(COMBINE)}"
            )
        strategy = STRATEGIES.get((localization.strategy, localization.combine))
        if strategy is None:
            names = sorted({name for name, _ in STRATEGIES})
            raise ConfigError(
                f"localization.strategy {localization.strategy!r} is not one of {', '.join(names)}"
            )
        z = localization.z_threshold_uT
        if not -FLUX_RANGE_UT < z < FLUX_RANGE_UT:
            raise ConfigError(
                f"localization.z_threshold_uT {z} is outside the magnetometer's range "
                f"(-{FLUX_RANGE_UT:g}, {FLUX_RANGE_UT:g})"
            )
        min_pulses = localization.min_pulses_between_borders
        if isinstance(min_pulses, bool) or not isinstance(min_pulses, int) or min_pulses < 0:
            raise ConfigError(
                f"localization.min_pulses_between_borders {min_pulses!r} must be an integer >= 0"
            )
        signal = BorderSignal(
            y_threshold_uT=border.y_threshold_uT,
            z_threshold_uT=float(z),
            post_left_us=border.post_left_us,
            post_right_us=border.post_right_us,
        )
        if localization.post_pairing not in POST_PAIRINGS:
            raise ConfigError(
                f"localization.post_pairing {localization.post_pairing!r} is not one of "
                f"{', '.join(POST_PAIRINGS)}"
            )
        if localization.border_at not in BORDER_AT:
            raise ConfigError(
                f"localization.border_at {localization.border_at!r} is not one of "
                f"{', '.join(BORDER_AT)}"
            )
        within_dip = localization.post_pairing == "within_dip"
        return cls(
            strategy=strategy,
            signal=signal,
            min_pulses=min_pulses,
            within_dip=within_dip,
            at_midpoint=within_dip
            and strategy is y_and_posts
            and localization.border_at == "midpoint",
        )

    def detect(
        self, frame: SensorFrame, pulse_sum_since_exit: int, seen: int = 0
    ) -> tuple[bool, int]:
        """Whether ``frame`` shows a border, and the posts seen so far in this dip.

        ``pulse_sum_since_exit`` is left + right pulses; ``seen`` the value this returned
        for the previous reading (0 when the exit began).
        """
        # Compare sums, not means: integer arithmetic, as the firmware will do it.
        if pulse_sum_since_exit < 2 * self.min_pulses:
            return False, 0
        return self.strategy(frame, self.signal, seen if self.within_dip else 0)
