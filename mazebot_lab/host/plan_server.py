"""The host's answers to the robot: the first plan, then "no change" or a new plan.

The robot asks once more than half its body is in a new cell, so the camera sees it there.
The host compares the camera's cell with the one the current plan expects and replans from
the camera's cell and heading when they differ or when the user changed the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mazebot_lab.config.schema import TargetChange
from mazebot_lab.errors import InvalidPlanError, TaskError
from mazebot_lab.geometry import CELL_M, Cell, Heading, Pose, nearest_cell
from mazebot_lab.host.route import Route, RoutePlanner
from mazebot_lab.link.messages import NoChange, Plan, PlanRequest


@dataclass
class PlanRecord:
    plan_id: int
    route: Route
    reason: str


@dataclass
class PlanServer:
    planner: RoutePlanner
    target: Cell
    target_changes: list[TargetChange] = field(default_factory=list)
    cell_tolerance_m: float = 0.0  # seen this far short of the expected cell: still in it
    plans: list[PlanRecord] = field(default_factory=list)
    failure: str | None = None  # why no plan could be made (the run is then lost)
    # update_target's summary of the pending changes, for the length of list it was made of
    _due_for: int = field(default=-1, init=False, repr=False)
    _earliest_s: float = field(default=math.inf, init=False, repr=False)
    _due_cells: set[Cell] = field(default_factory=set, init=False, repr=False)

    @property
    def current(self) -> PlanRecord:
        return self.plans[-1]

    @property
    def replans(self) -> int:
        return len(self.plans) - 1

    def first_plan(self, start: Cell, heading: Heading) -> Plan:
        route = self.planner.plan(start, heading, self.target)  # bad plans raise here
        return self._issue(route, "initial plan")

    def update_target(self, t_s: float, true_cell: Cell) -> None:
        """Apply the user's target changes that are due (by time or by the robot's cell)."""
        if not self._may_be_due(t_s, true_cell):  # most ticks: a long list is not walked
            return
        for change in list(self.target_changes):
            due_time = change.time_s is not None and t_s >= change.time_s
            due_cell = change.at_cell is not None and tuple(change.at_cell) == true_cell
            if due_time or due_cell:
                self.target_changes.remove(change)
                self.change_target((int(change.target[0]), int(change.target[1])))

    def _may_be_due(self, t_s: float, true_cell: Cell) -> bool:
        """Whether some pending change is due now: by the earliest time or a cell among them
        (both worked out again whenever the list of changes has changed)."""
        pending = len(self.target_changes)
        if self._due_for != pending:
            times = [c.time_s for c in self.target_changes if c.time_s is not None]
            self._earliest_s = min(times, default=math.inf)
            self._due_cells = {
                (int(c.at_cell[0]), int(c.at_cell[1]))
                for c in self.target_changes
                if c.at_cell is not None and len(c.at_cell) == 2
            }
            self._due_for = pending
        return t_s >= self._earliest_s or true_cell in self._due_cells

    def change_target(self, target: Cell) -> None:
        """The user picked a new target: the next plan request (or stop) replans to it."""
        self.target = target

    def answer(self, request: PlanRequest, camera: Pose) -> Plan | NoChange | None:
        """Reply to a plan request; None when no plan can be made (see ``failure``)."""
        cell = nearest_cell(camera.x_m, camera.y_m)
        heading = Heading.nearest(camera.theta_rad)
        plan = self.current
        cells = plan.route.cells
        i = request.action_index
        expected = cells[i] if i < len(cells) else None
        on_plan = expected is not None and (
            cell == expected or (i > 0 and cell == cells[i - 1] and self._near(camera, expected))
        )
        if request.plan_id != plan.plan_id:
            reason = f"robot runs plan {request.plan_id}, host expects {plan.plan_id}"
        elif not on_plan or expected is None:
            reason = f"robot seen in {list(cell)}, plan expects {list(expected or ())}"
        elif cells[-1] != self.target:
            # The new plan starts in the cell being entered (its rest replaces the old plan's),
            # even when the camera still sees the robot short of that cell's border.
            cell = expected
            reason = f"target changed to {list(self.target)}"
        else:
            return NoChange(plan.plan_id)
        return self._replan(cell, heading, reason)

    def _near(self, camera: Pose, cell: Cell) -> bool:
        """Is the camera's position within the tolerance of the cell's square?

        The robot asks just after its middle crossed into the expected cell, so a lagging or
        noisy frame may still show it in the cell it left, a little short of the border.
        """
        dx = max(cell[0] * CELL_M - camera.x_m, 0.0, camera.x_m - (cell[0] + 1) * CELL_M)
        dy = max(cell[1] * CELL_M - camera.y_m, 0.0, camera.y_m - (cell[1] + 1) * CELL_M)
        return dx * dx + dy * dy <= self.cell_tolerance_m**2

    def restart(self, camera: Pose, why: str) -> Plan | None:
        """A new plan for a robot that stopped short of the target."""
        cell = nearest_cell(camera.x_m, camera.y_m)
        return self._replan(cell, Heading.nearest(camera.theta_rad), why)

    def _replan(self, cell: Cell, heading: Heading, reason: str) -> Plan | None:
        try:
            route = self.planner.plan(cell, heading, self.target)
        except (TaskError, InvalidPlanError) as exc:
            self.failure = f"{reason}; no new plan: {exc}"
            return None
        return self._issue(route, reason)

    def _issue(self, route: Route, reason: str) -> Plan:
        plan_id = len(self.plans) % 65536
        self.plans.append(PlanRecord(plan_id, route, reason))
        return Plan(plan_id, tuple(route.actions))
