"""The plan buffer: the action codes of the current plan, in a fixed block of memory.

Its capacity is the longest plan one link frame carries, so every plan the host can send
fits (the firmware's ``mb_plan_t`` holds the same bytes).
"""

from __future__ import annotations

from collections.abc import Sequence

from mazebot_lab.link.codec import MAX_PLAN_ACTIONS

PLAN_CAPACITY = MAX_PLAN_ACTIONS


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
