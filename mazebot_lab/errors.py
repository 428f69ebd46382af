"""The exception hierarchy. Every message names the bad value."""


class MazebotError(Exception):
    """Base of every error mazebot_lab raises on purpose."""


class BadInputError(MazebotError, ValueError):
    """Bad user input (config, maze file, task, planner entry): exit status 2."""


class ConfigError(BadInputError):
    """A composed config that is well-typed but inconsistent (e.g. Table 4 bins overlap)."""


class MazeFormatError(BadInputError):
    """A maze file that cannot be read: unknown format, bad characters, wrong size."""


class MazeValidationError(BadInputError):
    """A maze that is read but not valid: not closed, one-sided walls."""


class TaskError(BadInputError):
    """A start, heading or target that does not fit the maze, or an unreachable target."""


class PlannerLoadError(BadInputError):
    """A planner entry that cannot be loaded (missing file, module or function)."""


class InvalidPlanError(MazebotError):
    """A planner's output that fails validation; a run records it as outcome invalid_plan."""


class RunInterrupted(SystemExit):
    """SIGINT or SIGTERM stopped a run; it exits with status 128 + the signal number once the
    run has closed its log and written its summary (outcome interrupted)."""

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum
