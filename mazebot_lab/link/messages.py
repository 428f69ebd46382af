"""The messages that cross the Bluetooth link between the host and the robot.

Host -> robot: a plan (one action code per cell, Table 1), "no change", or resume after a
front stop. Robot -> host: a plan request (more than half the body is in a new cell), the
end of a plan, a front stop. Each kind has a ``kind`` string for logs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, TypeVar

from mazebot_lab.robot.actions import ACTION_CODES

PLAN_ID_MAX = 65535  # a uint16 on the firmware
ACTION_INDEX_MAX = 65535

FinishReason = Literal["stop", "actions_ran_out"]
StopReason = Literal["front_stop"]
FINISH_REASONS: tuple[FinishReason, ...] = ("stop", "actions_ran_out")
STOP_REASONS: tuple[StopReason, ...] = ("front_stop",)


def _check_uint16(name: str, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= PLAN_ID_MAX:
        raise ValueError(f"{name} {value!r} must be an integer 0..{PLAN_ID_MAX}")


@dataclass(frozen=True, slots=True)
class Plan:
    """A new action sequence (one code per cell, at least one); its first action is for
    the next 'change orientation'."""

    kind: ClassVar[str] = "plan"
    plan_id: int
    actions: tuple[int, ...]

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        if not self.actions:
            raise ValueError("a plan needs at least one action (its last cell's stop)")
        bad = [a for a in self.actions if isinstance(a, bool) or a not in ACTION_CODES]
        if bad:
            raise ValueError(f"plan actions {bad} are not action codes 0..4")


@dataclass(frozen=True, slots=True)
class NoChange:
    """The host's answer to a plan request: keep executing plan ``plan_id``."""

    kind: ClassVar[str] = "no_change"
    plan_id: int

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)


@dataclass(frozen=True, slots=True)
class Resume:
    """A human cleared the obstacle after a front stop: carry on."""

    kind: ClassVar[str] = "resume"


@dataclass(frozen=True, slots=True)
class PlanRequest:
    """More than half the body is in the cell of ``action_index`` of plan ``plan_id``."""

    kind: ClassVar[str] = "plan_request"
    plan_id: int
    action_index: int

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        _check_uint16("action_index", self.action_index)


@dataclass(frozen=True, slots=True)
class PlanFinished:
    """The loop ended at ``action_index``: on action 4, or after the last action."""

    kind: ClassVar[str] = "plan_finished"
    plan_id: int
    action_index: int
    reason: FinishReason

    def __post_init__(self) -> None:
        _check_uint16("plan_id", self.plan_id)
        _check_uint16("action_index", self.action_index)
        if self.reason not in FINISH_REASONS:
            raise ValueError(f"finish reason {self.reason!r} is not one of {FINISH_REASONS}")


@dataclass(frozen=True, slots=True)
class Stopped:
    """The robot stopped completely and waits for a human (a front reading below 60 us)."""

    kind: ClassVar[str] = "stopped"
    reason: StopReason

    def __post_init__(self) -> None:
        if self.reason not in STOP_REASONS:
            raise ValueError(f"stop reason {self.reason!r} is not one of {STOP_REASONS}")


HostMessage = Plan | NoChange | Resume
RobotMessage = PlanRequest | PlanFinished | Stopped
Message = HostMessage | RobotMessage


M = TypeVar("M", bound=Message)


def to_payload(message: Message) -> dict[str, Any]:
    """The message's fields as JSON values (tuples as lists): the log's /link payload."""
    fields = dataclasses.asdict(message)
    return {k: list(v) if isinstance(v, tuple) else v for k, v in fields.items()}


def from_payload(cls: type[M], fields: Mapping[str, Any]) -> M:
    """The inverse of ``to_payload``; TypeError or ValueError for fields that do not fit."""
    values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
    return cls(**values)
