"""The paper's action codes, as the link and the firmware carry them.

Table 1: one action per cell (keep direction, turn left, turn right, turn back, stop).
Table 4: the control action of linear displacement (KD, TL, TR), as a small integer on the
firmware and by name in the log.
"""

from __future__ import annotations

import math
from enum import IntEnum, StrEnum


class Action(IntEnum):
    """Table 1's action codes."""

    KEEP = 0
    LEFT = 1
    RIGHT = 2
    BACK = 3
    STOP = 4

    @property
    def quarter_turns_clockwise(self) -> int:
        return (0, -1, 1, 2, 0)[self]

    @property
    def theta_r_rad(self) -> float:
        """The turn angle thetaR as Table 1 gives it.

        The paper's sign: turn left is -pi/2, so its thetaR is clockwise-positive, unlike the
        maze frame's counter-clockwise theta. Kept as published.
        """
        return self.quarter_turns_clockwise * (math.pi / 2)


ACTION_CODES = tuple(int(a) for a in Action)  # 0..4


class Decision(StrEnum):
    """Table 4's control actions for linear displacement."""

    KD = "KD"  # keep direction (robot in the middle, or position unknown)
    TL = "TL"  # turn left (close to the right border)
    TR = "TR"  # turn right (close to the left border)

    @property
    def code(self) -> int:
        """The decision's code on the firmware (KD 0, TL 1, TR 2)."""
        return DECISIONS.index(self)


DECISIONS = (Decision.KD, Decision.TL, Decision.TR)  # in code order
