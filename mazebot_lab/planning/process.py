"""A planner in a child process of its own, under limits (limits.py), speaking the planner
protocol (protocol.py): any program with ``planner=process``, a student's Python routine
(through worker.py) with ``planner=student``. Whatever goes wrong in the child is an
invalid plan with the reason; it never hangs or ends the run."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from mazebot_lab.errors import InvalidPlanError, PlannerLoadError
from mazebot_lab.planning.adjacency import Adjacency
from mazebot_lab.planning.limits import Limits, run_limited
from mazebot_lab.planning.protocol import decode_reply, encode_request

# What the planner prints is appended here, in the run directory.
OUTPUT_FILE = "planner_output.txt"
# One thread for numpy's BLAS: each of its threads reserves memory, and the address-space
# limit counts reservations.
_CHILD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


class ProcessPlanner:
    """plan(adjacency, start, target) for a program run once per call."""

    def __init__(
        self,
        argv: Sequence[str],
        width: int,
        limits: Limits,
        cwd: Path,
        output_dir: Path | None,
        name: str,
    ) -> None:
        self.argv = list(argv)
        self.width = width
        self.limits = limits
        self.cwd = cwd
        self.output_path = output_dir / OUTPUT_FILE if output_dir is not None else None
        self.name = name  # how reasons name it: "planner 'my_plan.py:plan'"

    def __call__(self, adjacency: Adjacency, start: int, target: int) -> object:
        request = encode_request(adjacency, self.width, start, target)
        if self.output_path is not None:
            self.output_path.parent.mkdir(parents=True, exist_ok=True)
        outcome = run_limited(
            self.argv,
            request,
            self.limits,
            # a path through every vertex, 8 bytes a vertex, twice over
            16 * int(adjacency.shape[0]) + 4096,
            self.cwd,
            self.output_path,
            env={**os.environ, **_CHILD_ENV},
        )
        if outcome.failure is not None:
            said = f" (its last output: {outcome.output_tail})" if outcome.output_tail else ""
            raise InvalidPlanError(f"{self.name} {outcome.failure}{said}")
        if not outcome.stdout.strip():
            raise InvalidPlanError(
                f"{self.name} exited (status {outcome.returncode}) without a reply on stdout"
            )
        return self._path(outcome.stdout)

    def _path(self, stdout: bytes) -> object:
        return decode_reply(stdout)


class StudentPlanner(ProcessPlanner):
    """A student's ``plan(adjacency, start, target)`` run by worker.py in a child process."""

    def __init__(
        self,
        entry: str,
        sparse: bool,
        width: int,
        limits: Limits,
        cwd: Path,
        output_dir: Path | None,
    ) -> None:
        argv = [sys.executable, "-m", "mazebot_lab.planning.worker", entry]
        super().__init__(
            [*argv, "--sparse"] if sparse else argv,
            width,
            limits,
            cwd,
            output_dir,
            f"planner {entry!r}",
        )

    def _path(self, stdout: bytes) -> object:
        try:
            reply = json.loads(stdout)
        except (ValueError, RecursionError):
            reply = None
        if isinstance(reply, dict):
            if "load_error" in reply:
                raise PlannerLoadError(str(reply["load_error"]))
            if "invalid" in reply:
                raise InvalidPlanError(str(reply["invalid"]))
        return decode_reply(stdout)
