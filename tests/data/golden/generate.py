"""Regenerate the golden vectors shared by the Python and C tests of the firmware.

    python tests/data/golden/generate.py

link_frames.json: byte strings and what the link codec makes of them (messages, dropped
frames by reason, skipped bytes), from mazebot_lab/link/codec.py. control_steps.json:
scenarios of control ticks (parameters, then per tick the frame in whole units, the host's
frames received and the expected outputs), from mazebot_lab/robot/ on the frames of short
recorded runs and of seeded random inputs. Regenerate only when the behaviour is meant to
change, and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from mazebot_lab.backends.replay import recorded_ticks
from mazebot_lab.config.from_log import run_config_from_yaml
from mazebot_lab.firmware.conformance import CLUTTER, LITERAL, record
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.firmware.vectors import frame_values, params_from_fields, sensor_frame, tick_record
from mazebot_lab.link.codec import Decoder, checksum, encode
from mazebot_lab.link.messages import (
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    Stopped,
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


def frame_bytes(body: bytes, check: int | None = None, end: bytes = b"\n") -> bytes:
    value = checksum(body) if check is None else check
    return b"$" + body + b"*" + f"{value:02X}".encode() + end


LINK_CASES: list[bytes] = [
    encode(Plan(7, (0, 1, 2, 0, 3, 0, 4))),
    encode(Plan(65535, (4,) * 286)),
    encode(NoChange(0)),
    encode(Resume()),
    encode(PlanRequest(3, 65535)),
    encode(PlanFinished(1, 2, "stop")),
    encode(PlanFinished(1, 2, "actions_ran_out")),
    encode(Stopped("front_stop")),
    frame_bytes(b"N,12", end=b"\r\n"),
    b"noise" + encode(Resume()) + b"tail",
    frame_bytes(b"P,0," + b"0" * 291),  # a longer plan than one frame can carry from a host
    frame_bytes(b"P,0," + b"0" * 292),  # oversize
    frame_bytes(b"N,12").lower(),  # lower-case checksum and kind
    frame_bytes(b"N,12", check=0),
    b"$N,12\n",
    b"$N,1" + encode(Resume()),  # truncated by the next '$'
    frame_bytes(b"N,012"),  # leading zero
    frame_bytes(b"N,65536"),
    frame_bytes(b"N,-1"),
    frame_bytes(b"N,1,2"),
    frame_bytes(b"P,1,"),
    frame_bytes(b"P,1,0125"),  # 5 is no action code
    frame_bytes(b"P,1,01,"),
    frame_bytes(b"R,"),
    frame_bytes(b"RR"),
    frame_bytes(b""),
    frame_bytes(b"F,1,2,Z"),
    frame_bytes(b"F,1,2,SE"),
    frame_bytes(b"X,G"),
    frame_bytes(b"Q,1"),
    frame_bytes(b",1"),
    b"$*\n",
    b"$" + bytes(range(0x80, 0x90)) + b"*00\n",
    b"\x00\xff$\r\n",
]


def link_frames() -> list[dict[str, Any]]:
    cases = []
    for data in LINK_CASES:
        decoder = Decoder()
        messages = decoder.feed(data)
        cases.append(
            {
                "bytes_hex": data.hex(),
                "messages": [{"kind": m.kind, **to_payload(m)} for m in messages],
                "dropped": dict(sorted(decoder.dropped.items())),
                "skipped_bytes": decoder.skipped_bytes,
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


def main() -> None:
    (HERE / "link_frames.json").write_text(json.dumps(link_frames(), indent=1) + "\n")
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
    main()
