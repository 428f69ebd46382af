"""The maze frame helpers: how far a robot's front is from the nearest cell border."""

from __future__ import annotations

import math

import pytest

from mazebot_lab.geometry import CELL_M, Pose, border_offset_m, cell_centre_m


@pytest.mark.parametrize("theta_rad", [0.0, math.pi / 2, math.pi, -math.pi / 2, 0.1, -0.1])
def test_a_robot_at_a_cell_centre_has_its_front_a_half_cell_less_its_half_length_away(
    theta_rad: float,
) -> None:
    x_m, y_m = cell_centre_m((2, 3))
    assert border_offset_m(Pose(x_m, y_m, theta_rad), 0.055) == pytest.approx(0.092 - 0.055)


def test_a_front_on_the_border_is_at_zero_and_the_offset_never_exceeds_half_a_cell() -> None:
    assert border_offset_m(Pose(CELL_M - 0.055, 0.5 * CELL_M, 0.0), 0.055) == pytest.approx(0.0)
    for k in range(40):
        offset = border_offset_m(Pose(0.3 + k * 0.01, 0.5 * CELL_M, math.pi), 0.055)
        assert 0.0 <= offset <= CELL_M / 2 + 1e-12
