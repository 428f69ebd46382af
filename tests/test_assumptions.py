"""The list of assumed model values (conf/assumptions/paper.yaml): every key is in the
composed config where it applies, numeric, with its nominal inside its range; and the model
against a paper fact that no value was fitted to (tests/test_calibration.py checks the
others: Table 3's rows, y below -300 uT only near borders, the posts read inside 0-38/0-39)."""

from __future__ import annotations

import pytest
from calibration_scripts import load
from hydra import compose, initialize_config_module
from omegaconf import DictConfig, OmegaConf

from mazebot_lab.config.build import build_run_config
from mazebot_lab.config.schema import AssumptionEntry
from mazebot_lab.config.store import register
from mazebot_lab.errors import ConfigError
from mazebot_lab.sweep.design import resolve

table3 = load("table3")
turns = load("turns")


def composed(overrides: list[str]) -> DictConfig:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return compose("config", overrides=overrides)


def group_overrides(entry: AssumptionEntry) -> list[str]:
    """The group choices under which an entry applies: `lighting.name=sunlight` is in use
    with lighting=sunlight, `landmarks.type=type_b` with landmarks=type_b."""
    return [f"{c.split('.', 1)[0]}={c.split('=', 1)[1]}" for c in entry.when]


ENTRIES = build_run_config(composed([])).assumptions.entries


def test_the_list_covers_the_values_the_paper_does_not_give() -> None:
    keys = {e.key for e in ENTRIES}
    for key in (
        "maze.partition_thickness_m",
        "robot.sensors.0.x_m",  # the front sensors' recess
        "sensors.reflectance.post_specular_width_rad",
        "sensors.reflectance.post_mean_us",
        "robot.motors.max_wheel_speed_mps",
        "robot.motors.left_gain",
        "robot.motors.dead_zone_duty",
        "robot.motors.coast_time_constant_s",
        "robot.wheel_track_m",
        "landmarks.moment_Am2",
        "landmarks.depth_m",
        "sensors.magnetometer.offset_uT.1",
        "sensors.camera.position_noise_m",
        "sensors.camera.rate_hz",
        "lighting.ambient_td_us",
        "lighting.direct_td_us",
    ):
        assert key in keys, key
    fitted = {e.key: e.fitted_to or "" for e in ENTRIES}
    assert "Table 2" in fitted["robot.wheel_track_m"]
    assert "Table 2" in fitted["robot.motors.coast_time_constant_s"]
    assert "Table 3" in fitted["sensors.reflectance.partition_slope_us_per_cm"]
    assert "Table 3" in fitted["sensors.reflectance.partition_intercept_us"]


@pytest.mark.parametrize(
    "when", sorted({tuple(e.when) for e in ENTRIES}), ids=lambda w: ",".join(w) or "always"
)
def test_every_entry_is_a_number_of_the_config_inside_its_range(when: tuple[str, ...]) -> None:
    entries = [e for e in ENTRIES if tuple(e.when) == when]
    cfg = composed(group_overrides(entries[0]))
    resolved = resolve(entries, lambda key: OmegaConf.select(cfg, key))
    assert [a.key for a in resolved] == [e.key for e in entries]  # all apply here
    for a, e in zip(resolved, entries, strict=True):
        assert e.reason, e.key
        assert e.low <= a.nominal <= e.high, e.key
        for tied in a.tied:
            assert OmegaConf.select(cfg, tied) == a.nominal, tied
        for tied in a.tied_negated:
            assert OmegaConf.select(cfg, tied) == -a.nominal, tied


def test_a_bad_entry_is_refused_with_its_key_named() -> None:
    cfg = composed([])

    def lookup(key: str) -> object:
        return OmegaConf.select(cfg, key)

    bad = [
        (AssumptionEntry("robot.wheel_track_m", 0.095, 0.099), "outside"),
        (AssumptionEntry("robot.no_such_key_m", 0.0, 1.0), "not a number"),
        (AssumptionEntry("robot.name", 0.0, 1.0), "not a number"),
        (AssumptionEntry("robot.wheel_track_m", 0.09, 0.08), "below high"),
        (AssumptionEntry("robot.wheel_track_m", 0.08, 0.1, tied=["robot.nope"]), "tied key"),
    ]
    for entry, words in bad:
        with pytest.raises(ConfigError, match=words) as caught:
            resolve([entry], lookup)
        assert entry.key in str(caught.value)


# ---------------------------------------------------------------- validation: facts not fitted


def test_the_15_pulse_entrance_ends_near_the_cell_centre() -> None:
    """Section 6.2: ne = 15 pulses from the border bring the robot to the next cell's centre.
    The coasting and the track were fitted to Table 2's turns, the side sensors placed from
    the geometry; where the entrance ends (with the coasting) was not fitted."""
    cfg = table3.compose(["lighting=standard"])
    along_cm = [r[1] for seed in range(6) if (r := turns.one_turn(cfg, 1, seed))]
    assert len(along_cm) == 6
    assert all(abs(a) < 2.0 for a in along_cm), along_cm  # within 2 cm of the centre
