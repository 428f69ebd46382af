"""Table 1: one action code per cell of a path, and back from codes to cells.

The codes themselves are the robot's (``mazebot_lab.robot.actions.Action``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from mazebot_lab.geometry import Cell, Heading, step
from mazebot_lab.robot.actions import Action

# A turn of k quarter turns clockwise (mod 4) -> the action that makes it.
_TURN_ACTION = {0: Action.KEEP, 1: Action.RIGHT, 2: Action.BACK, 3: Action.LEFT}


def heading_towards(a: Cell, b: Cell) -> Heading | None:
    """The heading from cell a to an adjacent cell b; None when they are not adjacent."""
    return next((h for h in Heading if step(a, h) == b), None)


def path_to_actions(cells: Sequence[Cell], heading: Heading) -> list[int]:
    """One action code per cell: turn to face the next cell; the last cell is 4 (stop).

    ``heading`` is the robot's initial heading in the first cell; in every later cell the
    robot arrives facing the way it moved.
    """
    if not cells:
        raise ValueError("an empty path has no actions")
    actions: list[int] = []
    for i in range(len(cells) - 1):
        a, b = cells[i], cells[i + 1]
        towards = heading_towards(a, b)
        if towards is None:
            raise ValueError(f"path cells {i} and {i + 1}, {a} and {b}, are not adjacent")
        actions.append(int(_TURN_ACTION[(towards - heading) % 4]))
        heading = towards
    actions.append(int(Action.STOP))
    return actions


def _moves(actions: Sequence[int], heading: Heading) -> Iterator[Heading]:
    """The heading of each move the robot makes, up to the first stop."""
    for i, code in enumerate(actions):
        try:
            action = Action(code)
        except ValueError:
            raise ValueError(f"action {i} is {code!r}, not a Table 1 code 0..4") from None
        if action is Action.STOP:
            return
        heading = heading.turned(action.quarter_turns_clockwise)
        yield heading


def actions_to_cells(actions: Sequence[int], start: Cell, heading: Heading) -> list[Cell]:
    """The cells a robot visits executing ``actions`` from ``start`` facing ``heading``."""
    cells = [start]
    for move in _moves(actions, heading):
        cells.append(step(cells[-1], move))
    return cells


def heading_after(actions: Sequence[int], heading: Heading) -> Heading:
    """The robot's heading once it has executed ``actions`` (up to the first stop)."""
    for move in _moves(actions, heading):
        heading = move
    return heading
