"""What the controller reports for the log's /events: a code and integer arguments.

The control core (Python or C) emits only the code and its arguments; the text is written
here, on the host, as the /events topic's ``type`` and ``detail``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from mazebot_lab.link.messages import FINISH_REASONS
from mazebot_lab.robot.operation import OPERATIONS

MAX_ARGS = 5  # mb_event_t.args


class EventCode(IntEnum):
    """The kinds of event; the lower-case name is the /events ``type``."""

    BORDER_DETECTED = 0  # action_index, y_uT, z_uT, tdL_us, tdR_us
    FRONT_STOP = 1  # front_left_us, front_right_us
    PLAN_REQUEST = 2  # plan_id, action_index
    PLAN_FINISHED = 3  # plan_id, action_index, FINISH_REASONS index
    PLAN_RECEIVED = 4  # plan_id, PLAN_STARTS index
    RESUMED = 5  # the Operation code resumed
    PLAN_REJECTED = 6  # plan_id, actions, the plan buffer's capacity
    HEADING_CORRECTION = 7  # pulse-sum gap (right post - left post), signed ticks (+ TL)


# How many arguments each code carries.
ARITY = {
    EventCode.BORDER_DETECTED: 5,
    EventCode.FRONT_STOP: 2,
    EventCode.PLAN_REQUEST: 2,
    EventCode.PLAN_FINISHED: 3,
    EventCode.PLAN_RECEIVED: 2,
    EventCode.RESUMED: 1,
    EventCode.PLAN_REJECTED: 3,
    EventCode.HEADING_CORRECTION: 2,
}

# Where a received plan takes over (PLAN_RECEIVED's second argument).
PLAN_STARTS = ("starts here", "in this cell", "in the cell being entered", "in the next cell")
STARTS_HERE, IN_THIS_CELL, IN_CELL_ENTERED, IN_NEXT_CELL = range(len(PLAN_STARTS))


@dataclass(frozen=True, slots=True)
class ControllerEvent:
    """One event: ``code`` and its integer ``args``."""

    code: EventCode
    args: tuple[int, ...] = ()

    @property
    def type(self) -> str:
        return self.code.name.lower()

    @property
    def detail(self) -> str:
        return event_detail(self)


def event_detail(event: ControllerEvent) -> str:
    """The /events ``detail`` text of ``event``."""
    a = event.args
    match event.code:
        case EventCode.BORDER_DETECTED:
            return (
                f"entering plan cell {a[0]}: y {a[1]} uT, z {a[2]} uT, tdL {a[3]} us, tdR {a[4]} us"
            )
        case EventCode.FRONT_STOP:
            return f"front td {a[0]}, {a[1]} us"
        case EventCode.PLAN_REQUEST:
            return f"plan {a[0]} cell {a[1]}"
        case EventCode.PLAN_FINISHED:
            return f"plan {a[0]} cell {a[1]}: {FINISH_REASONS[a[2]]}"
        case EventCode.PLAN_RECEIVED:
            if a[1] == STARTS_HERE:
                return f"plan {a[0]} starts here"
            return f"plan {a[0]} replaces the rest {PLAN_STARTS[a[1]]}"
        case EventCode.RESUMED:
            return OPERATIONS[a[0]].value
        case EventCode.PLAN_REJECTED:
            return f"plan {a[0]} of {a[1]} actions is longer than the plan buffer ({a[2]})"
        case EventCode.HEADING_CORRECTION:
            turn = "TL" if a[1] > 0 else "TR"
            return f"posts {a[0] / 2:+.1f} pulses apart: {abs(a[1])} {turn}"
