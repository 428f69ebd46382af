"""The onboard controller: supervising and executive levels and border detection, wired.

Pure: ``step(frame, inbox)`` takes one tick's sensor frame and link messages and returns the
motor command and the robot's messages. No physics, no I/O, no clock: the simulator, a log
replay and the firmware's control core all drive the same logic. It is built from a
``ControllerParams`` (integers only), which ``mazebot_lab.firmware.params`` derives from the
composed config.
"""

from __future__ import annotations

from collections.abc import Sequence

from mazebot_lab.link.messages import HostMessage
from mazebot_lab.robot.frames import ControlFrame, SensorFrame
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.supervisor import ControllerState, Supervisor, TickOutput


class OnboardController:
    """The robot's control logic for one run; build a new one for each run."""

    implementation = "python"

    def __init__(self, params: ControllerParams) -> None:
        self.params = params
        self._supervisor = Supervisor(params)

    def step(self, frame: SensorFrame, inbox: Sequence[HostMessage]) -> TickOutput:
        """One control tick (20 Hz on the robot) on the frame in whole units."""
        return self._supervisor.step(ControlFrame.of(frame), inbox)

    @property
    def state(self) -> ControllerState:
        """A copy of the controller's state."""
        return self._supervisor.state
