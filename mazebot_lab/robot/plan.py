"""The plan buffer: the action codes of the current plan, in a fixed block of memory.

Its capacity (MB_PLAN_CAPACITY in the firmware, whose state holds the same bytes) is more
than the longest path of a 16 x 16 maze; the link refuses longer plans.
"""

from __future__ import annotations

from collections.abc import Sequence

PLAN_CAPACITY = 286


class PlanBuffer:
    """Up to PLAN_CAPACITY action codes; ``load`` replaces them all."""

    __slots__ = ("_codes", "length")

    def __init__(self) -> None:
        self._codes = bytearray(PLAN_CAPACITY)
        self.length = 0

    def load(self, actions: Sequence[int]) -> bool:
        """Take ``actions``; False (and the buffer unchanged) when they do not fit."""
        if len(actions) > PLAN_CAPACITY:
            return False
        self._codes[: len(actions)] = bytes(actions)
        self.length = len(actions)
        return True

    def __getitem__(self, index: int) -> int:
        if not 0 <= index < self.length:
            raise IndexError(f"plan index {index} outside 0..{self.length - 1}")
        return self._codes[index]

    def __len__(self) -> int:
        return self.length

    def codes(self) -> tuple[int, ...]:
        return tuple(self._codes[: self.length])

    def copy(self) -> PlanBuffer:
        other = PlanBuffer()
        other.load(self.codes())
        return other
