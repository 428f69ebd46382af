"""The simulated Bluetooth link: messages arrive after a latency, or are lost."""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

import numpy as np

M = TypeVar("M")


class LinkChannel(Generic[M]):
    """One direction of the link, in sim time. Loss is drawn from the run's generator."""

    def __init__(self, latency_s: float, loss_rate: float, rng: np.random.Generator) -> None:
        if latency_s < 0 or not 0 <= loss_rate <= 1:
            raise ValueError(f"link latency {latency_s} s / loss rate {loss_rate} out of range")
        self.latency_s = latency_s
        self.loss_rate = loss_rate
        self.rng = rng
        self._queue: deque[tuple[float, M]] = deque()
        self.sent = 0
        self.lost = 0

    def send(self, message: M, t_s: float) -> bool:
        """Queue a message; False when the link loses it."""
        self.sent += 1
        if self.loss_rate and self.rng.random() < self.loss_rate:
            self.lost += 1
            return False
        self._queue.append((t_s + self.latency_s, message))
        return True

    def deliver(self, t_s: float) -> list[M]:
        """Every message due by ``t_s``, in the order sent."""
        out: list[M] = []
        while self._queue and self._queue[0][0] <= t_s + 1e-12:
            out.append(self._queue.popleft()[1])
        return out
