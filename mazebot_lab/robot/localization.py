"""Cell-border detection (section 6.3): when the robot's front is crossing a border.

Two strategies (``ControllerParams.strategy``):

- ``y_and_posts`` (this paper): the magnetometer's y axis below the threshold while both
  side sensors see the border's posts (near-zero td). ``within_dip`` says how strictly
  "simultaneous" is read: 0 (``same_frame``), both posts and the dip in one 20 Hz reading;
  1 (``within_dip``), each post seen while y is below the threshold, not necessarily in
  the same reading as the other one. A robot that crosses the border at a yaw psi sees
  its two posts about b tan(psi) apart (the side sensors' beams turn with the body, so b
  is the 172 mm between the posts' faces: 2.1 cm at 10 degrees in the model,
  calibration/heading.py), and a post glints for
  only about 3 cm of travel, so ``same_frame`` misses borders that the dip (about 4 cm
  long) still brackets.
- ``y_and_z`` (Skrabanek and Vodicka 2016): the y and z axes, no reflective sensors.
  ``localization.combine`` says how the two are read together: ``either`` (default,
  ``Strategy.Y_AND_Z``), one axis past its threshold confirms a landmark; ``both``
  (``Strategy.Y_AND_Z_BOTH``), the two in the same reading. This paper says only that the
  earlier system used them "simultaneously" and that the z axis showed signals "in a large
  distance from the landmarks"; such signals can only cause false borders if z alone
  suffices, so ``either`` is the reading that shows the reported failure, and ``both`` the
  stricter alternative. The z axis picks up the maze's metal parts far from any landmark,
  which is why the paper dropped it.

A debounce ignores any detection until the robot has driven ``min_pulses_between_borders``
(the mean of both wheels) since the exit began, so a border just crossed is not seen twice.
"""

from __future__ import annotations

from mazebot_lab.robot.frames import ControlFrame
from mazebot_lab.robot.params import ControllerParams, Strategy

_SIDE_LEFT, _SIDE_RIGHT = 2, 3  # indices into ControlFrame.td_us
_Y, _Z = 1, 2  # indices into ControlFrame.mag_uT

# Which posts a y_and_posts detector has seen during the current dip (bit 0 left, 1 right).
POST_LEFT, POST_RIGHT = 1, 2
BOTH_POSTS = POST_LEFT | POST_RIGHT


def posts_in_frame(frame: ControlFrame, params: ControllerParams) -> int:
    """The posts the side sensors see in this reading, as POST_LEFT | POST_RIGHT bits."""
    td_left, td_right = frame.td_us[_SIDE_LEFT], frame.td_us[_SIDE_RIGHT]
    seen = 0
    if params.post_left_us[0] <= td_left <= params.post_left_us[1]:
        seen |= POST_LEFT
    if params.post_right_us[0] <= td_right <= params.post_right_us[1]:
        seen |= POST_RIGHT
    return seen


def y_and_posts(frame: ControlFrame, params: ControllerParams, seen: int) -> tuple[bool, int]:
    """This paper: y below the threshold while the side sensors see both posts.

    ``seen`` is what was seen earlier in the current dip (0 with same_frame pairing).
    """
    if frame.mag_uT[_Y] >= params.y_below_uT:
        return False, 0
    seen |= posts_in_frame(frame, params)
    return seen == BOTH_POSTS, seen


def y_and_z(frame: ControlFrame, params: ControllerParams) -> bool:
    """The 2016 system: either magnetometer axis confirms a landmark (combine=either), or
    both in the same reading (combine=both); no reflective sensors."""
    y_dip = frame.mag_uT[_Y] < params.y_below_uT
    z_rise = frame.mag_uT[_Z] > params.z_above_uT
    if params.strategy == Strategy.Y_AND_Z_BOTH:
        return y_dip and z_rise
    return y_dip or z_rise


class BorderDetector:
    """The configured strategy, its thresholds and the debounce, for the per-tick check."""

    def __init__(self, params: ControllerParams) -> None:
        self._params = params
        self._min_sum = 2 * params.min_pulses_between_borders
        self.at_midpoint = bool(params.at_midpoint)

    def detect(
        self, frame: ControlFrame, pulse_sum_since_exit: int, seen: int = 0
    ) -> tuple[bool, int]:
        """Whether ``frame`` shows a border, and the posts seen so far in this dip.

        ``pulse_sum_since_exit`` is left + right pulses; ``seen`` the value this returned
        for the previous reading (0 when the exit began).
        """
        p = self._params
        # Compare sums, not means: integer arithmetic, as the firmware does it.
        if pulse_sum_since_exit < self._min_sum:
            return False, 0
        if p.strategy != Strategy.Y_AND_POSTS:
            return y_and_z(frame, p), 0
        return y_and_posts(frame, p, seen if p.within_dip else 0)
