"""The supervising level's operations: by name in the log, by code on the firmware."""

from __future__ import annotations

from enum import StrEnum


class Operation(StrEnum):
    """The log's /control/state ``operation``."""

    IDLE = "idle"
    CHANGE_ORIENTATION = "change_orientation"
    EXIT_CELL = "exit_cell"
    ENTER_CELL = "enter_cell"
    STOPPED = "stopped"

    @property
    def code(self) -> int:
        """The operation's code on the firmware (the order above, from 0)."""
        return OPERATIONS.index(self)


OPERATIONS = tuple(Operation)
