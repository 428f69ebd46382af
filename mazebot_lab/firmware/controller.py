"""``controller.implementation=firmware``: the C control core stepping in place of the
Python controller, with the same inputs and outputs (``OnboardController``'s)."""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from functools import cache
from typing import Any

from mazebot_lab.firmware.build import build_library
from mazebot_lab.firmware.structs import (
    CoreLibrary,
    MbFrame,
    MbMessage,
    MbOutput,
    MbState,
    to_struct,
)
from mazebot_lab.link.messages import (
    FINISH_REASONS,
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotMessage,
    Stopped,
)
from mazebot_lab.robot.actions import DECISIONS
from mazebot_lab.robot.events import ARITY, ControllerEvent, EventCode
from mazebot_lab.robot.frames import ControlFrame, MotorCommand, SensorFrame
from mazebot_lab.robot.operation import OPERATIONS
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.supervisor import TickOutput

NO_DECISION = 255


@cache
def core_library() -> CoreLibrary:
    """The control core built for the host (once per process) and loaded."""
    path, _ = build_library()
    return CoreLibrary(path)


def build_id() -> str:
    """The loaded library's build hash."""
    return core_library().path.stem.removeprefix("libmbcore-")


def to_frame(frame: ControlFrame) -> MbFrame:
    c = MbFrame()
    c.td_us[:] = frame.td_us
    c.mag_uT[:] = frame.mag_uT
    c.enc_left, c.enc_right = frame.enc_left, frame.enc_right
    return c


def to_message(message: HostMessage | RobotMessage) -> tuple[MbMessage, object]:
    """The C message and the buffer its plan codes live in (keep it while the C reads)."""
    c = MbMessage()
    c.kind = ord(KINDS[type(message)])
    buffer: object = None
    if isinstance(message, Plan | NoChange | PlanRequest | PlanFinished):
        c.plan_id = message.plan_id
    if isinstance(message, Plan):
        codes = (ctypes.c_uint8 * len(message.actions))(*message.actions)
        c.n_actions = len(message.actions)
        c.actions = ctypes.cast(codes, ctypes.POINTER(ctypes.c_uint8))
        buffer = codes
    elif isinstance(message, PlanRequest | PlanFinished):
        c.action_index = message.action_index
    if isinstance(message, PlanFinished):
        c.reason = FINISH_REASONS.index(message.reason)
    return c, buffer


KINDS: dict[type, str] = {
    Plan: "P",
    NoChange: "N",
    Resume: "R",
    PlanRequest: "Q",
    PlanFinished: "F",
    Stopped: "X",
}


def from_message(c: MbMessage) -> HostMessage | RobotMessage:
    """A C message as the link message it is; ValueError for one that is not."""
    kind = chr(c.kind)
    if kind == "P":
        if c.packed:
            codes = (c.actions[i // 2] >> (4 * (i % 2)) & 15 for i in range(c.n_actions))
            return Plan(c.plan_id, tuple(codes))
        return Plan(c.plan_id, tuple(c.actions[i] for i in range(c.n_actions)))
    if kind == "N":
        return NoChange(c.plan_id)
    if kind == "R":
        return Resume()
    if kind == "Q":
        return PlanRequest(c.plan_id, c.action_index)
    if kind == "F":
        return PlanFinished(c.plan_id, c.action_index, FINISH_REASONS[c.reason])
    if kind == "X":
        return Stopped("front_stop")
    raise ValueError(f"message kind {kind!r} is not a link message")


def _robot_message(c: MbMessage) -> RobotMessage:
    message = from_message(c)
    if not isinstance(message, PlanRequest | PlanFinished | Stopped):
        raise ValueError(f"the core sent a host message {message!r}")
    return message


def from_output(out: MbOutput) -> TickOutput:
    return tick_output(out, tuple(_robot_message(m) for m in out.outbox[: out.n_outbox]))


def tick_output(out: Any, outbox: tuple[RobotMessage, ...] = ()) -> TickOutput:
    """A tick's output struct of the core (the host library's, or one read from the AVR's
    memory: the same fields) as the Python controller's, with ``outbox`` its messages."""
    c = out.command
    events = []
    for e in out.events[: min(out.n_events, len(out.events))]:
        code = EventCode(e.code)
        events.append(ControllerEvent(code, tuple(e.args[: ARITY[code]])))
    return TickOutput(
        command=MotorCommand(
            c.duty_left,
            c.duty_right,
            c.dir_left,
            c.dir_right,
            c.stop_left_at,
            c.stop_right_at,
            c.stop_sum_at,
        ),
        outbox=outbox,
        operation=OPERATIONS[out.operation].value,
        action_index=out.action_index,
        action_code=None if out.action_code < 0 else out.action_code,
        decision=None if out.decision == NO_DECISION else DECISIONS[out.decision].value,
        enc_left_since_reset=out.enc_left_since_reset,
        enc_right_since_reset=out.enc_right_since_reset,
        events=tuple(events),
    )


class FirmwareController:
    """The firmware's control core for one run, built from the same ``ControllerParams``."""

    implementation = "firmware"

    def __init__(self, params: ControllerParams) -> None:
        self.params = params
        self._lib = core_library()
        self._params = to_struct(params)
        self._state = MbState()
        self._out = MbOutput()
        self._lib.init(ctypes.byref(self._state))

    def step(self, frame: SensorFrame, inbox: Sequence[HostMessage]) -> TickOutput:
        """One control tick, as ``OnboardController.step``."""
        lib, state, params, out = self._lib, self._state, self._params, self._out
        c_frame = to_frame(ControlFrame.of(frame))
        lib.tick_begin(ctypes.byref(out))
        for message in inbox:
            c_message, _keep = to_message(message)
            lib.receive(
                ctypes.byref(state),
                ctypes.byref(params),
                ctypes.byref(c_frame),
                ctypes.byref(c_message),
                ctypes.byref(out),
            )
        lib.run(ctypes.byref(state), ctypes.byref(params), ctypes.byref(c_frame), ctypes.byref(out))
        return from_output(out)
