"""``python -m mazebot_lab.planning.worker ENTRY [--sparse]``: a student's Python routine
behind the planner protocol (protocol.py), run by the host in a child process of its own.

It loads ENTRY (PATH.py:function or module:function, relative to its working directory),
reads one request on stdin, calls the routine on the adjacency matrix rebuilt from it and
writes one reply on stdout: ``{"path": [...]}``, ``{"invalid": reason}`` for a routine that
raised or returned no vertex sequence, or ``{"load_error": reason}``. Whatever the routine
prints goes to stderr, which the host keeps in a bounded file.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from mazebot_lab.errors import InvalidPlanError, PlannerLoadError
from mazebot_lab.planning.protocol import adjacency_from_request
from mazebot_lab.planning.student import load_entry
from mazebot_lab.planning.validate import call_planner, plan_vertices


def main(argv: list[str]) -> int:
    reply_fd = os.dup(1)
    os.dup2(2, 1)  # the routine's print() lands with its stderr, never in the reply
    with os.fdopen(reply_fd, "w") as reply:
        reply.write(json.dumps(_answer(argv)) + "\n")
    return 0


def _answer(argv: list[str]) -> dict[str, object]:
    entry, sparse = argv[0], "--sparse" in argv[1:]
    try:
        plan = load_entry(entry, Path.cwd())
    except PlannerLoadError as exc:
        return {"load_error": str(exc)}
    request = json.load(sys.stdin)
    adjacency = adjacency_from_request(request, sparse)
    try:
        output = call_planner(plan, adjacency, request["start"], request["target"])
        return {"path": plan_vertices(output)}
    except InvalidPlanError as exc:
        return {"invalid": str(exc)}


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
