"""A run served live to Foxglove: every recorded message, as it is recorded, over Foxglove's
WebSocket protocol (foxglove-sdk's server) on 127.0.0.1.

The server advertises every topic of the log with the log's own schemas, so Foxglove shows
the same panels live as from the file. Messages go out at ``speed`` sim seconds per wall
second (the run is held back to that pace; 0 lets it run as fast as it can). The maze and
the robot model are recorded once at the start: a client that subscribes later gets them
again at once.
"""

from __future__ import annotations

import threading
import time

import foxglove
from foxglove.websocket import ChannelView, Client, ServerListener

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.topics import MAZE, SCENE_MAZE, SCENE_ROBOT, TOPICS

HOST = "127.0.0.1"
LATCHED = frozenset({MAZE, SCENE_MAZE, SCENE_ROBOT})  # recorded once, needed by every client


class LiveServer:
    """Foxglove's WebSocket server for one run; ``publish`` is the recorder's sink."""

    def __init__(self, port: int, speed: float, name: str = "mazebot_lab") -> None:
        if speed < 0:
            raise LogError(f"backend.live_speed={speed}: a pace must be >= 0 (0: no pacing)")
        if not 0 <= port <= 65535:
            raise LogError(f"backend.live_port={port} is not a TCP port (0 ... 65535)")
        self.speed = speed
        self._context = foxglove.Context()
        self._channels = {
            topic: foxglove.Channel(
                topic,
                schema=foxglove.Schema(
                    name=spec.schema_name, encoding=spec.schema_encoding, data=spec.schema_bytes
                ),
                message_encoding=spec.message_encoding,
                context=self._context,
            )
            for topic, spec in TOPICS.items()
        }
        self._latched: dict[str, tuple[int, bytes]] = {}
        self._lock = threading.Lock()
        self._start: tuple[float, int] | None = None  # wall time (s), log time (ns)
        try:
            self._server = foxglove.start_server(
                name=name,
                host=HOST,
                port=port,
                context=self._context,
                server_listener=_Resender(self),
            )
        except Exception as e:  # the SDK raises its own error types for a port in use
            raise LogError(f"backend.live_port={port}: cannot serve on {HOST}: {e}") from None
        self.port: int = self._server.port

    @property
    def url(self) -> str:
        return f"ws://{HOST}:{self.port}"

    def publish(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Send one message (log time in ns), first waiting for its time at the set pace."""
        if self.speed > 0:
            now_s = time.monotonic()
            if self._start is None:
                self._start = (now_s, log_time_ns)
            due_s = self._start[0] + (log_time_ns - self._start[1]) / 1e9 / self.speed
            if due_s > now_s:
                time.sleep(due_s - now_s)
        if topic in LATCHED:
            with self._lock:
                self._latched[topic] = (log_time_ns, data)
        self._channels[topic].log(data, log_time=log_time_ns)

    def resend_latched(self, topic: str) -> None:
        with self._lock:
            latched = self._latched.get(topic)
        if latched is not None:
            self._channels[topic].log(latched[1], log_time=latched[0])

    def close(self) -> None:
        self._server.stop()


class _Resender(ServerListener):
    """A late subscriber to the maze or the robot model gets its one message again."""

    def __init__(self, server: LiveServer) -> None:
        self._server = server

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self._server.resend_latched(channel.topic)
