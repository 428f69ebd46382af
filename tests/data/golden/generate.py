"""Regenerate the golden vectors shared by the Python and C tests of the firmware.

    python tests/data/golden/generate.py

link_frames.json: byte strings and what the link codec makes of them (the frames that pass
the framing checks, the messages parsed from them, dropped frames by reason), from
mazebot_lab/link/codec.py (``python tests/data/golden/generate.py link`` writes this file
alone). control_steps.json:
scenarios of control ticks (parameters, then per tick the frame in whole units, the host's
frames received and the expected outputs), from mazebot_lab/robot/ on the frames of short
recorded runs and of seeded random inputs. Regenerate only when the behaviour is meant to
change, and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from mazebot_lab.backends.replay import recorded_ticks
from mazebot_lab.config.from_log import run_config_from_yaml
from mazebot_lab.firmware.conformance import CLUTTER, LITERAL, record
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.firmware.vectors import frame_values, params_from_fields, sensor_frame, tick_record
from mazebot_lab.link.codec import Decoder, FrameDecoder, cobs_encode, crc16, encode
from mazebot_lab.link.messages import (
    Ack,
    Heartbeat,
    Hello,
    HelloReply,
    HostMessage,
    NoChange,
    Plan,
    PlanChunk,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotEvent,
    Stop,
    Stopped,
    Telemetry,
    to_payload,
)
from mazebot_lab.logs.loader import require_mazebot_log
from mazebot_lab.logs.topics import META_CONFIG
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.robot.frames import ControlFrame
from mazebot_lab.robot.params import ControllerParams

HERE = Path(__file__).resolve().parent
TICKS_PER_RUN = 400
RUNS = {
    "lab1_default": ("maze=lab1",),
    "lab2_literal": ("maze=lab2", "seed=1", *LITERAL),
    "lab3_sunlight_on_and_off": (
        "maze=lab3",
        "lighting=sunlight",
        "sensors.reflectance.mode=on_and_off",
    ),
    "lab3_clutter_y_and_z": ("maze=lab3", "localization=y_and_z", *CLUTTER),
}


def frame_bytes(seq: int, kind: int, payload: bytes, length: int | None = None) -> bytes:
    """A frame built by hand: any type, payload and LEN, with a right CRC."""
    body = bytes([len(payload) if length is None else length, seq, kind]) + payload
    return cobs_encode(body + crc16(body).to_bytes(2, "little")) + b"\x00"


TELEMETRY = Telemetry(
    513, (2000, 48, 61, 0), (-12, -301, 400), 123456, -5, 2, -1, -1, 255, 120, 50, 1, 0, -32768,
    32767, 1
)  # fmt: skip
GOOD = encode(3, NoChange(7))
LINK_CASES: list[bytes] = [
    encode(1, Hello()),
    encode(2, PlanChunk(7, 7, 0, (0, 1, 2, 0, 3, 0, 4))),
    encode(255, PlanChunk(65535, 286, 256, (4,) * 30)),
    encode(9, PlanChunk(1, 40, 32, (1, 2, 3, 4, 0, 1, 2, 3))),
    GOOD,
    encode(4, Resume()),
    encode(5, Stop()),
    encode(0, Ack(3, 0)),
    encode(0, Ack(255, 2)),
    encode(0, Heartbeat()),
    encode(0, HelloReply(1, 1, 0, 0xDEADBEEF, 286, 7)),
    encode(9, PlanRequest(7, 3)),
    encode(10, PlanFinished(7, 6, "stop")),
    encode(11, PlanFinished(1, 2, "actions_ran_out")),
    encode(12, Stopped("front_stop")),
    encode(0, TELEMETRY),
    encode(0, RobotEvent(0, (1, -300, 20, 30, 31))),
    encode(0, RobotEvent(102, ())),
    b"\x00\x00" + encode(1, Resume()) + b"\x00",  # empty frames around one
    GOOD[:-3] + b"\x00",  # bytes lost inside a COBS block
    b"\x02\x01\x00",  # short
    b"\x07" * 60 + b"\x00" + GOOD,  # oversize, then a good frame
    frame_bytes(3, 0x03, bytes([7, 0]), length=3),  # LEN one too many
    GOOD[:-2] + bytes([GOOD[-2] ^ 1]) + b"\x00",  # CRC
    frame_bytes(1, 0x7F, b""),  # unknown type
    frame_bytes(1, 0x03, b"\x07"),  # no_change one byte short
    frame_bytes(1, 0x01, b""),  # hello without its version
    frame_bytes(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 2, 0x50])),  # action code 5
    frame_bytes(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 1, 0x10])),  # an odd count's spare nibble
    frame_bytes(1, 0x02, bytes([7, 0, 1, 0, 0, 0, 2, 0x10])),  # runs past its total
    frame_bytes(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 0])),  # no codes
    frame_bytes(1, 0x02, bytes([7, 0, 99, 0, 0, 0, 33]) + bytes(17)),  # 33 codes
    frame_bytes(1, 0x02, bytes([7, 0, 7, 0, 0, 0, 2])),  # its codes missing
    frame_bytes(1, 0x04, b"\x00"),  # resume with a payload
    frame_bytes(0, 0x10, bytes([1, 3])),  # ack status 3
    frame_bytes(0, 0x83, bytes([7, 0, 6, 0, 2])),  # finish reason 2
    frame_bytes(0, 0x84, b"\x01"),  # stop reason 1
    frame_bytes(0, 0x85, bytes(36)),  # telemetry one byte short
    frame_bytes(0, 0x85, bytes(31) + b"\x04" + bytes(5)),  # telemetry with a bad dirs byte
    frame_bytes(0, 0x86, bytes([1, 6]) + bytes(24)),  # six event arguments
    frame_bytes(0, 0x86, bytes([1, 2]) + bytes(4)),  # two arguments announced, one given
    bytes(range(1, 200)) + b"\x00",  # noise, oversize
    b"\xff" * 10 + b"\x00",  # a code byte past the end
]


def link_frames() -> list[dict[str, Any]]:
    cases = []
    for data in LINK_CASES:
        framing = FrameDecoder()
        raw = framing.feed_raw(data)
        decoder = Decoder()
        frames = decoder.feed(data)
        cases.append(
            {
                "bytes_hex": data.hex(),
                "frames": [
                    {"seq": r.seq, "type": r.type, "payload_hex": r.payload.hex()} for r in raw
                ],
                "messages": [
                    {"seq": f.seq, "kind": f.message.kind, **to_payload(f.message)} for f in frames
                ],
                "dropped": dict(sorted(decoder.dropped.items())),
            }
        )
    return cases


def scenario(
    name: str, params: ControllerParams, ticks: list[tuple[ControlFrame, list[HostMessage]]]
) -> dict[str, Any]:
    controller = OnboardController(params)
    records = []
    for frame, inbox in ticks:
        sensed = sensor_frame(frame_values(frame))
        records.append(tick_record(frame, inbox, controller.step(sensed, inbox)))
    return {"name": name, "params": dataclasses.asdict(params), "ticks": records}


def recorded(name: str, overrides: tuple[str, ...], out_dir: Path) -> dict[str, Any]:
    log = record(name, overrides, out_dir)
    params = params_from_config(run_config_from_yaml(require_mazebot_log(log)[META_CONFIG]))
    ticks = [(ControlFrame.of(f), inbox) for f, inbox, _ in recorded_ticks(log)[:TICKS_PER_RUN]]
    return scenario(name, params, ticks)


def random_inputs(
    params: ControllerParams, seed: int, n: int
) -> list[tuple[ControlFrame, list[HostMessage]]]:
    """Frames and messages drawn at random around the thresholds, encoders counting on."""
    rng = np.random.default_rng(seed)
    enc = [0, 0]
    ticks: list[tuple[ControlFrame, list[HostMessage]]] = []
    plan_id = 0
    for _ in range(n):
        enc[0] += int(rng.integers(0, 3))
        enc[1] += int(rng.integers(0, 3))
        td = tuple(
            int(rng.choice([0, 20, 38, 39, 40, 59, 60, 80, 81, 140, 141, 150, 151, 500, 2000]))
            for _ in range(4)
        )
        mag = (
            0,
            int(rng.choice([-500, -301, -300, -299, -150, -149, 20])),
            int(rng.choice([-45, 150, 151, 400])),
        )
        inbox: list[HostMessage] = []
        r = rng.random()
        if r < 0.04:
            plan_id += 1
            inbox.append(
                Plan(plan_id, tuple(int(a) for a in rng.integers(0, 5, int(rng.integers(1, 8)))))
            )
        elif r < 0.07:
            inbox.append(Resume())
        elif r < 0.09:
            inbox.append(NoChange(plan_id))
        ticks.append((ControlFrame(td, mag, enc[0], enc[1]), inbox))  # type: ignore[arg-type]
    return ticks


def main(argv: list[str]) -> None:
    (HERE / "link_frames.json").write_text(json.dumps(link_frames(), indent=1) + "\n")
    if argv == ["link"]:
        return
    with tempfile.TemporaryDirectory() as tmp:
        scenarios = [recorded(name, overrides, Path(tmp)) for name, overrides in RUNS.items()]
    base = params_from_fields(scenarios[0]["params"])
    variants = {
        "random_default": base,
        "random_y_and_z_no_hold": dataclasses.replace(base, strategy=1, hold_at_borders=0),
        "random_same_frame_debounced": dataclasses.replace(
            base, within_dip=0, at_midpoint=0, min_pulses_between_borders=3, turn_settle_ticks=0
        ),
    }
    for i, (name, params) in enumerate(variants.items()):
        scenarios.append(scenario(name, params, random_inputs(params, i, 600)))
    (HERE / "control_steps.json").write_text(json.dumps(scenarios, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
