"""The calibration scripts, at small size: Table 3 holds at the positions it names, the
front sensors do not stop a robot turning at a cell centre, sunlight makes them stop in
open space, the detector sees every border crossing (the hold covering the posts' glints),
and Table 2's turns come out right in closed loop."""

from __future__ import annotations

from calibration_scripts import load

table3 = load("table3")
border = load("border")
turns = load("turns")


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
    # Each draw is a robot (its sensors' gains and shares of the light): nearly all stop.
    assert table3.open_space_front(sun, 30, 1, window)["stop_fraction"] >= 0.9
    comp = table3.compose(["lighting=sunlight", "sensors.reflectance.mode=on_and_off"])
    assert table3.open_space_front(comp, 30, 1, window)["stop_fraction"] == 0.0


def test_y_dips_only_around_borders_and_the_detector_sees_every_crossing() -> None:
    cfg = table3.compose(["lighting=standard"])
    hold = border.dip_windows(cfg, seed=1, threshold_uT=cfg.controller.hold_below_uT)
    for row in [*border.dip_windows(cfg, seed=1), *hold]:
        assert row["dips"] == row["crossings"] and row["stray_dips"] == 0, row
    # The hold (Table 4 keeps direction) covers every post glint, from any lateral offset.
    hold_from = max(row["s_window_cm"][0] for row in hold)
    hold_to = min(row["s_window_cm"][1] for row in hold)
    for row in border.detections(cfg, passes=2, seed=1):
        assert row["detected"] == 1.0 and row["stray_detections"] == 0, row
        if "glint_s_cm" in row:
            assert hold_from < row["glint_s_cm"][0] and row["glint_s_cm"][1] < hold_to, row


def test_table2_turns_turn_what_table1_says_in_closed_loop() -> None:
    ev = turns.evidence(seeds=12)
    for name, row in ev["turns"].items():
        assert row["measured"] == row["runs"], name
        assert abs(row["error_mean_deg"]) < 1.5 and row["error_sd_deg"] < 3.0, (name, row)
        # The entrance leaves the robot within a centimetre or so of the cell's centre.
        assert abs(row["start_along_mean_cm"]) < 1.5, (name, row)
