"""The share of the body in the new cell, from ground truth (the plan-request check)."""

from __future__ import annotations

import math

import pytest

from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.report.crossings import body_fraction_past_border

LENGTH_M, WIDTH_M = 0.110, 0.094


def test_a_robot_square_to_the_border_1_cm_past_it_has_60_percent_in() -> None:
    # Facing north, its centre 1 cm past the border y = 2 cells: 5.5 + 1 of 11 cm.
    pose = Pose(1.5 * CELL_M, 2 * CELL_M + 0.01, math.pi / 2)
    assert body_fraction_past_border(pose, LENGTH_M, WIDTH_M) == pytest.approx(6.5 / 11, abs=0.02)


@pytest.mark.parametrize("theta_rad", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_half_the_body_is_in_when_its_centre_is_on_the_border(theta_rad: float) -> None:
    x_m = 2 * CELL_M if abs(math.cos(theta_rad)) > 0.5 else 1.5 * CELL_M
    y_m = 1.5 * CELL_M if abs(math.cos(theta_rad)) > 0.5 else 2 * CELL_M
    fraction = body_fraction_past_border(Pose(x_m, y_m, theta_rad), LENGTH_M, WIDTH_M)
    assert fraction == pytest.approx(0.5, abs=0.03)


def test_a_yawed_robot_counts_by_area_and_faces_the_side_it_drives_to() -> None:
    # Facing west at 10 degrees of yaw, its centre 1 cm short of the border x = 1 cell.
    pose = Pose(CELL_M + 0.01, 0.5 * CELL_M, math.pi - math.radians(10))
    fraction = body_fraction_past_border(pose, LENGTH_M, WIDTH_M)
    assert 0.3 < fraction < 0.5
