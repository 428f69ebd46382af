"""``live=true`` serves a run to Foxglove over its WebSocket protocol, as the run goes.

A client connects as Foxglove does (subprotocol ``foxglove.sdk.v1``), subscribes to
every advertised channel and must receive the maze scene, the robot and the sensors.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import re
import struct
import subprocess
import sys
from pathlib import Path

import websockets

ROOT = Path(__file__).resolve().parents[1]
WANTED = {"/scene/maze", "/scene/robot", "/tf", "/sensors/reflectance", "/sensors/magnetometer"}
MESSAGE_DATA = 0x01  # binary opcode of a message on a subscription


async def receive(url: str, timeout_s: float) -> tuple[dict[str, str], dict[str, int]]:
    """Schema name per advertised topic, and messages received per topic."""
    schemas: dict[str, str] = {}
    topics: dict[int, str] = {}
    received: dict[str, int] = {}
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:  # type: ignore[list-item]

        async def loop() -> None:
            next_id = 0
            async for frame in ws:
                if isinstance(frame, str):
                    message = json.loads(frame)
                    if message.get("op") != "advertise":
                        continue
                    subscriptions = []
                    for channel in message["channels"]:
                        schemas[channel["topic"]] = channel["schemaName"]
                        topics[next_id] = channel["topic"]
                        subscriptions.append({"id": next_id, "channelId": channel["id"]})
                        next_id += 1
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
                elif frame[0] == MESSAGE_DATA:
                    (subscription,) = struct.unpack_from("<I", frame, 1)
                    topic = topics[subscription]
                    received[topic] = received.get(topic, 0) + 1
                    if all(received.get(t, 0) >= 2 or (t.startswith("/scene") and t in received)
                           for t in WANTED):  # fmt: skip
                        return

        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(loop(), timeout_s)
    return schemas, received


def test_a_live_run_streams_the_scene_and_the_sensors(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "mazebot_lab", "live=true", "backend.live_port=0",
         "backend.max_sim_time_s=20", f"hydra.run.dir={tmp_path / 'run'}"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        url = None
        for line in proc.stdout:
            found = re.search(r"live: (ws://127\.0\.0\.1:\d+)", line)
            if found:
                url = found.group(1)
                break
        assert url is not None, proc.stderr.read() if proc.stderr else ""
        schemas, received = asyncio.run(receive(url, timeout_s=20))
    finally:
        proc.kill()
        proc.communicate()
    assert schemas["/scene/maze"] == "foxglove.SceneUpdate"
    assert schemas["/tf"] == "foxglove.FrameTransform"
    assert schemas["/sensors/reflectance"] == "mazebot_lab.Reflectance"
    assert set(received) >= WANTED, received
    assert received["/sensors/reflectance"] >= 2
