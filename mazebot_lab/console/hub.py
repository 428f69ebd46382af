"""Fans the run's messages out to every open page, from the run's thread to the server's loop."""

from __future__ import annotations

import asyncio
import contextlib
from typing import Any

Message = dict[str, Any]


class Hub:
    """Keeps the current run's messages (a page that opens mid-run draws the whole trail) and
    one queue per connected page. ``publish`` may be called from any thread."""

    def __init__(self) -> None:
        self._loop: asyncio.AbstractEventLoop | None = None
        self._history: list[Message] = []
        self._queues: set[asyncio.Queue[Message]] = set()

    def bind(self, loop: asyncio.AbstractEventLoop) -> None:
        """The loop the pages are served from (set when the server starts)."""
        self._loop = loop

    def publish(self, message: Message) -> None:
        loop = self._loop
        if loop is None or loop.is_closed():
            return  # nobody can be listening
        with contextlib.suppress(RuntimeError):  # the loop closed meanwhile: shutting down
            loop.call_soon_threadsafe(self._fan_out, message)

    def _fan_out(self, message: Message) -> None:
        if message["type"] == "start":  # a new run: its messages replace the last run's
            self._history.clear()
        self._history.append(message)
        for queue in self._queues:
            queue.put_nowait(message)

    def subscribe(self) -> asyncio.Queue[Message]:
        """A queue that first holds the current run's messages so far, then each new one.
        Call on the server's loop."""
        queue: asyncio.Queue[Message] = asyncio.Queue()
        for message in self._history:
            queue.put_nowait(message)
        self._queues.add(queue)
        return queue

    def unsubscribe(self, queue: asyncio.Queue[Message]) -> None:
        self._queues.discard(queue)
