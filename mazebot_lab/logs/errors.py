"""Errors about log files: every message names the file and the bad value."""

from mazebot_lab.errors import BadInputError


class LogError(BadInputError):
    """A log file that cannot be used: missing, not MCAP, not a mazebot_lab log, no such topic."""
