"""The simulated serial link: bytes at the baud rate, after a latency, some lost or corrupted.

One ``ByteChannel`` is one direction. Bytes leave the sender one every 10 / baud seconds
(8N1: ten bits a byte) once the line is free, arrive ``latency_s`` after their last bit, a
whole frame (up to and including its 0x00) is lost with ``loss_rate`` and each arriving byte
has one random bit flipped with ``corruption_rate``. Every draw comes from the run's
generator, and none is drawn for a rate of 0, so a clean link leaves the run's other draws as
they were.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass
class _Burst:
    first_s: float  # when its first byte arrives
    data: bytes
    taken: int = 0  # bytes delivered so far


class ByteChannel:
    """One direction of the link in sim time."""

    def __init__(
        self,
        baudrate: int,
        latency_s: float,
        loss_rate: float,
        corruption_rate: float,
        rng: np.random.Generator,
    ) -> None:
        if baudrate < 1 or latency_s < 0:
            raise ValueError(f"link baud rate {baudrate} / latency {latency_s} s out of range")
        for name, rate in (("loss", loss_rate), ("corruption", corruption_rate)):
            if not 0 <= rate <= 1:
                raise ValueError(f"link {name} rate {rate} is not in [0, 1]")
        self.byte_s = 10.0 / baudrate
        self.latency_s = latency_s
        self.loss_rate = loss_rate
        self.corruption_rate = corruption_rate
        self.rng = rng
        self._free_s = 0.0  # when the line has sent everything queued so far
        self._bursts: deque[_Burst] = deque()
        self.bytes_sent = 0
        self.frames_lost = 0
        self.bytes_lost = 0
        self.bytes_corrupted = 0
        self._lost: list[int] = []  # sizes of the frames lost since drain_lost

    def backlog(self, t_s: float) -> int:
        """Bytes written but not yet on the line at ``t_s`` (the sender's buffer)."""
        waiting = (self._free_s - t_s) / self.byte_s
        return max(0, math.ceil(waiting - 1e-9))

    def send(self, data: bytes, t_s: float) -> None:
        """Write ``data`` (whole frames, each ending in 0x00) at ``t_s``."""
        if not data:
            return
        start = max(t_s, self._free_s)
        self._free_s = start + len(data) * self.byte_s
        self.bytes_sent += len(data)
        kept = data
        if self.loss_rate:
            frames = data.split(b"\x00")
            tail = frames.pop()  # after the last 0x00: part of a frame, or empty
            parts = [f + b"\x00" for f in frames] + ([tail] if tail else [])
            lost = self.rng.random(len(parts)) < self.loss_rate
            at = 0
            for part, gone in zip(parts, lost, strict=True):
                if gone:
                    self.frames_lost += 1
                    self.bytes_lost += len(part)
                    self._lost.append(len(part))
                else:
                    self._queue(start + at * self.byte_s, part)
                at += len(part)
            return
        self._queue(start, kept)

    def _queue(self, start_s: float, data: bytes) -> None:
        if not data:
            return
        if self.corruption_rate:
            hit = self.rng.random(len(data)) < self.corruption_rate
            if hit.any():
                buffer = bytearray(data)
                for i in np.flatnonzero(hit):
                    buffer[i] ^= 1 << int(self.rng.integers(8))
                self.bytes_corrupted += int(hit.sum())
                data = bytes(buffer)
        # A byte arrives when its last bit has crossed, plus the latency.
        self._bursts.append(_Burst(start_s + self.byte_s + self.latency_s, data))

    def drain_lost(self) -> list[int]:
        """The sizes of the frames lost since the last call (for the log)."""
        lost, self._lost = self._lost, []
        return lost

    def deliver(self, t_s: float) -> bytes:
        """Every byte that has arrived by ``t_s``, in order."""
        out = bytearray()
        while self._bursts:
            burst = self._bursts[0]
            arrived = math.floor((t_s - burst.first_s) / self.byte_s + 1e-9) + 1
            if arrived <= burst.taken:
                break
            arrived = min(arrived, len(burst.data))
            out += burst.data[burst.taken : arrived]
            burst.taken = arrived
            if arrived < len(burst.data):
                break
            self._bursts.popleft()
        return bytes(out)
