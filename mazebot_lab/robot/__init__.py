"""The robot's onboard control logic: supervisor, executive, border detection, tables."""

from mazebot_lab.robot.controller import OnboardController, plan_request_pulses
from mazebot_lab.robot.supervisor import ControllerEvent, ControllerState, Operation, TickOutput
from mazebot_lab.robot.tables import ControlTables, Decision

__all__ = [
    "ControlTables",
    "ControllerEvent",
    "ControllerState",
    "Decision",
    "OnboardController",
    "Operation",
    "TickOutput",
    "plan_request_pulses",
]
