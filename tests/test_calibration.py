"""The calibration scripts, at small size: Table 3 holds at the positions it names, the
front sensors do not stop a robot turning at a cell centre, sunlight makes them stop in
open space, and every border crossing gives the detector at least 2 readings."""

from __future__ import annotations

from calibration_scripts import load

table3 = load("table3")
border = load("border")


def test_table3_holds_for_at_least_95_percent_of_readings_at_each_position() -> None:
    cfg = table3.compose(["lighting=standard"])
    rows = table3.table3(cfg, samples=60, seed=1)
    assert len(rows) == 12
    for row in rows:
        assert row["tdL_inside"] >= 0.95, row
        assert row["tdR_inside"] >= 0.95, row


def test_front_sensors_at_a_cell_centre_read_above_the_60_us_stop() -> None:
    cfg = table3.compose(["lighting=standard"])
    assert table3.front_at_cell_centre(cfg, samples=60, seed=1)["above_stop_fraction"] == 1.0


def test_sunlight_stops_the_robot_in_open_space_and_on_and_off_does_not() -> None:
    sun = table3.compose(["lighting=sunlight"])
    window = sun.lighting.window_azimuth_rad
    assert table3.open_space_front(sun, 30, 1, window)["below_stop_fraction"] == 1.0
    comp = table3.compose(["lighting=sunlight", "sensors.reflectance.mode=on_and_off"])
    assert table3.open_space_front(comp, 30, 1, window + 3.1416)["below_stop_fraction"] == 0.0


def test_y_dips_only_around_borders_and_each_crossing_gives_2_detector_readings() -> None:
    cfg = table3.compose(["lighting=standard"])
    for row in border.dip_windows(cfg, seed=1):
        assert row["dips"] == row["crossings"] and row["stray_dips"] == 0, row
    for row in border.detections(cfg, passes=2, seed=1):
        assert row["at_least_2"] == 1.0 and row["stray_detections"] == 0, row
