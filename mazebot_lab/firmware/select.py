"""Which implementation of the onboard controller runs: ``controller.implementation``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from mazebot_lab.errors import ConfigError
from mazebot_lab.link.messages import HostMessage
from mazebot_lab.robot.frames import SensorFrame
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.supervisor import TickOutput
from mazebot_lab.robot.tables import IMPLEMENTATIONS

META_FIRMWARE_BUILD = "firmware_build"  # the log metadata key of the core library's hash


class Controller(Protocol):
    """What the simulator and the replay step: ``OnboardController``'s interface."""

    implementation: str
    params: ControllerParams

    def step(self, frame: SensorFrame, inbox: Sequence[HostMessage]) -> TickOutput: ...


def build_controller(params: ControllerParams, implementation: str) -> Controller:
    """A fresh controller of ``implementation`` (python | firmware) built from ``params``."""
    if implementation == "python":
        from mazebot_lab.robot.controller import OnboardController

        return OnboardController(params)
    if implementation == "firmware":
        from mazebot_lab.firmware.controller import FirmwareController

        return FirmwareController(params)
    raise ConfigError(
        f"controller.implementation {implementation!r} is not one of {', '.join(IMPLEMENTATIONS)}"
    )


def controller_metadata(implementation: str) -> dict[str, str]:
    """The log metadata that says what ran: the core library's build hash for firmware."""
    if implementation != "firmware":
        return {}
    from mazebot_lab.firmware.controller import build_id

    return {META_FIRMWARE_BUILD: build_id()}
