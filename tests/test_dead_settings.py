"""No dead settings: each numeric leaf of the shipped robot, sensors, lighting, landmarks,
controller and localization configs, perturbed, changes the run's log, or it is listed
here as inert in that run, with the reason and, where one exists, the run it acts in."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from settings_probe import composed, log_digest, numeric_leaves, with_value

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError

GROUPS = ("robot", "sensors", "lighting", "landmarks", "controller", "localization")
# The base run turns back, drives, turns right twice and left once in lab1 (14 s).
BASE = ["maze=lab1", "task.heading=S", "backend.max_sim_time_s=14"]
SCENARIOS = {
    "base": BASE,
    "sunlight": [*BASE, "lighting=sunlight", "backend.max_sim_time_s=8"],
    "on_and_off": [
        *BASE,
        "lighting=sunlight",
        "sensors.reflectance.mode=on_and_off",
        "backend.max_sim_time_s=4",
    ],
    "office": [*BASE, "lighting=office", "backend.max_sim_time_s=4"],
    "clutter": [
        *BASE,
        "landmarks.clutter.sources_per_cell=2",
        "landmarks.clutter.moment_Am2=0.3",
        "backend.max_sim_time_s=6",
    ],
    "y_and_z": [*BASE, "localization=y_and_z", "backend.max_sim_time_s=8"],
    # both axes in one reading: z's threshold times the detection
    "y_and_z_both": [
        *BASE,
        "localization=y_and_z",
        "localization.combine=both",
        "backend.max_sim_time_s=8",
    ],
    # a weaker left motor: the robot yaws, and its heading correction acts
    "asymmetric": [*BASE, "robot.motors.left_gain=0.85"],
    # a bad link: frames lost and bytes corrupted, so frames are sent again
    "lossy": [*BASE, "backend.link.loss_rate=0.3", "backend.link.corruption_rate=0.01"],
}

# key -> (why it does not act in the base run, the scenario it acts in, or None: nowhere
# among these runs, and the reason says why).
INERT: dict[str, tuple[str, str | None]] = {
    **{
        key: (
            "driving freely the joints never reach their force limits, and a run ends at its "
            "first contact (outcome collision), where the body's mass, corners and traction "
            "would begin to matter",
            None,
        )
        for key in (
            "robot.body_corner_radius_m",
            "robot.mass_kg",
            "robot.max_force_n",
            "robot.max_torque_nm",
        )
    },
    "robot.sensors[0].height_m": (
        "a sensor's height matters for a wall's shadow of the sun",
        "sunlight",
    ),
    "robot.sensors[1].height_m": (
        "a sensor's height matters for a wall's shadow of the sun",
        "sunlight",
    ),
    "robot.sensors[2].height_m": (
        "a sensor's height matters for a wall's shadow of the sun",
        "sunlight",
    ),
    "robot.sensors[3].height_m": (
        "a sensor's height matters for a wall's shadow of the sun",
        "sunlight",
    ),
    "sensors.reflectance.on_and_off_pairs": ("read in on_and_off mode only", "on_and_off"),
    "sensors.reflectance.charge_time_us": (
        "2 us more of a read of up to 2000 us moves the first encoder poll after a read by "
        "2 us, which no disc edge meets",
        None,
    ),
    "sensors.camera.cell_tolerance_m": (
        "the host compares it only when the camera sees the robot off the cell its plan "
        "expects, which no plan request of these runs meets",
        None,
    ),
    "sensors.camera.image_log_hz": (
        "frames are logged only when sensors.camera.mode=image renders them (0: none by "
        "default); none of these runs does, and any other value is refused in truth mode; "
        "tests/test_camera_image_log.py checks that it puts frames in the log",
        None,
    ),
    "lighting.window_elevation_rad": ("no window in standard lighting", "sunlight"),
    "lighting.direct_half_power_rad": ("no window in standard lighting", "sunlight"),
    "lighting.wall_height_m": ("a wall's shadow of the sun; no window here", "sunlight"),
    "lighting.flicker_hz": ("no flicker in standard lighting", "office"),
    "lighting.flicker_depth": ("no flicker in standard lighting", "office"),
    "landmarks.clutter.moment_Am2": ("no clutter by default", "clutter"),
    "landmarks.clutter.depth_m": ("no clutter by default", "clutter"),
    "landmarks.clutter.tilt_rad": ("no clutter by default", "clutter"),
    "controller.front_stop_us": ("no front reading in the base run comes near it", "sunlight"),
    "controller.turn_settle_ticks": (
        "a cap: the wheels stop well within 20 ticks; it would act only for wheels that never "
        "stop, and a run ends at its first contact",
        None,
    ),
    "controller.hold_below_uT": (
        "no glint in the base run falls where the change moves the hold",
        "asymmetric",
    ),
    "controller.correction_deg_per_tick": (
        "no yaw in the base run asks for a correction",
        "asymmetric",
    ),
    "controller.heading_baseline_m": (
        "no yaw in the base run asks for a correction",
        "asymmetric",
    ),
    "controller.max_correction_ticks": ("no yaw in the base run reaches the cap", "asymmetric"),
    "controller.border.y_threshold_uT": (
        "with both posts needed, the posts time the detection, not the depth of the dip",
        "y_and_z",
    ),
    "controller.linear.td_right_bins_us[1][1]": ("few readings fall near 80 us", "asymmetric"),
    **{
        key: (
            "moving the edge by 40 us changes a decision only for readings in the band it "
            "moves together with the other side's reading in a column (row) whose decisions "
            "differ there (left 81-120 us with the right below 40 or above 140; left 151-190 us "
            "with the right above 80; right 141-180 us with the left above 150), and no "
            "reading of these runs does",
            None,
        )
        for key in (
            "controller.linear.td_left_bins_us[1][1]",
            "controller.linear.td_left_bins_us[2][1]",
            "controller.linear.td_right_bins_us[2][1]",
        )
    },
    "localization.z_threshold_uT": ("read by y_and_z only", "y_and_z_both"),
    "backend.link.resend_s": (
        "no frame is lost in the base run: every acknowledgement comes within 0.2 s",
        "lossy",
    ),
    "backend.link.max_resends": ("no frame is lost in the base run", "lossy"),
    "localization.min_pulses_between_borders": (
        "0 to 1 pulse: no border shows within a pulse of the exit's start",
        None,
    ),
}
# Table 3 (sensors.table3): the paper's measurement, which the reflectance model is
# calibrated against; calibration/table3.py and the sensor-calibration report read it.
for key in [
    "sensors.table3.close_gap_m",
    *(
        f"sensors.table3.rows[{row}].{field}[{end}]"
        for row in range(12)
        for field in ("partitions", "td_left_us", "td_right_us")
        for end in (0, 1)
    ),
]:
    INERT[key] = ("Table 3 is what the model is checked against; no run reads it", None)
for side in ("left", "right"):  # 'keep' and 'stop' count no pulses: their drive is unused
    for action in (0, 4):
        for field in ("duty", "dir"):
            INERT[f"controller.spot_turns[{action}].{field}[{0 if side == 'left' else 1}]"] = (
                f"action {action} counts 0 pulses: its {field} never drives a wheel",
                None,
            )

# Where the generic change (x 1.2, or +1) moves nothing a run can show, a change that does.
PERTURB: dict[str, float | int] = {
    # a mains flicker sampled at 20 Hz: 100 and 120 Hz both read the same phase each tick
    "lighting.flicker_hz": 110.0,
    # 8 cm up, a sensor sees over the walls that shadow it at 2 cm
    **{f"robot.sensors[{i}].height_m": 0.08 for i in range(4)},
    "controller.hold_below_uT": -75.0,  # the hold begins further from the landmark
    "controller.correction_deg_per_tick": 7.8,  # half the ticks per degree of yaw
    "controller.max_correction_ticks": 1,
    "controller.heading_baseline_m": 0.094,  # the side sensors' spacing: twice the ticks
    "controller.border.post_right_us[1]": 100,  # a partition within 7 cm reads as a post
    "localization.z_threshold_uT": 50.0,
    "controller.detection_lead_m": 0.03,  # 16 to 19 mm is still 9 pulses; 30 mm is 10
    "lighting.direct_half_power_rad": 1.0,  # sensors further off the window's axis get its light
    "lighting.wall_height_m": 0.05,  # half-height walls shade less of the floor
    # the host heartbeats every 0.5 s when it has nothing else to say: a watchdog shorter
    # than that stops the motors between heartbeats
    "backend.link.watchdog_s": 0.3,
    # telemetry comes every 0.1 s: a host that calls 0.05 s of quiet silence says so
    "backend.link.silence_s": 0.05,
    "backend.link.max_resends": 1,  # a frame lost twice is given up
}

# Keys no value but the shipped one composes, with the rule that fixes them.
FIXED = {
    **{f"controller.spot_turns[{i}].action": "Table 1's code: a row's own index" for i in range(5)},
    "controller.spot_turns[4].pulses[0]": "stop counts no pulses",
    "controller.spot_turns[4].pulses[1]": "stop counts no pulses",
    **{
        f"controller.linear.td_{side}_bins_us[{i}][{j}]": "the bins span 0..2000 us"
        for side in ("left", "right")
        for i, j in ((0, 0), (3, 1))
    },
}


def candidates(key: str, value: float | int) -> list[float | int]:
    """Values to move ``key`` to, in order, none of them ``value``."""
    if key in PERTURB:
        return [PERTURB[key]]
    if key.endswith(("dir[0]", "dir[1]")):
        return [1 - int(value)]
    if isinstance(value, int):
        values: list[float | int] = [max(value + 1, round(value * 1.5)), value - 1, value // 2]
    else:
        values = [value * 1.2 if value else 0.01, value * 0.8, value * 0.5]
    return [v for v in values if v != value]


def perturbed(cfg: RunConfig, key: str, value: float | int) -> Iterator[RunConfig]:
    """``cfg`` with ``key`` moved off its value, one candidate after another.

    Table 4's bins move an inner edge together with the next bin's start.
    """
    if "bins_us[" in key:
        i, j = (int(part.rstrip("]")) for part in key.split("[")[1:])
        if j == 0 or i == 3:
            return  # a range end (fixed), or an inner start moved with the bin before
        changed = with_value(cfg, key, int(value) + 40)
        yield with_value(changed, key.replace(f"[{i}][1]", f"[{i + 1}][0]"), int(value) + 41)
        return
    for candidate in candidates(key, value):
        yield with_value(cfg, key, candidate)


def perturbed_digest(cfg: RunConfig, key: str, value: float | int, log: Path) -> str | None:
    """The log digest of the first perturbation of ``key`` that the run takes, else None."""
    for changed in perturbed(cfg, key, value):
        try:
            return log_digest(changed, log)
        except ConfigError:
            continue
    return None


_digests: dict[str, str] = {}


def scenario_digest(name: str, log_dir: Path) -> str:
    if name not in _digests:
        _digests[name] = log_digest(composed(SCENARIOS[name]), log_dir / f"{name}.mcap")
    return _digests[name]


def leaf_keys() -> list[str]:
    cfg = composed(BASE)
    keys = [key for group in GROUPS for key, _ in numeric_leaves(getattr(cfg, group), group)]
    keys += [key for key, _ in numeric_leaves(cfg.backend.link, "backend.link")]
    return [k for k in keys if not (k.endswith("][0]") and "bins_us[" in k and "[0][0]" not in k)]


@pytest.mark.parametrize("key", leaf_keys())
def test_a_setting_changes_the_log_or_is_listed_as_inert(key: str, tmp_path: Path) -> None:
    scenario = "base" if key in FIXED else INERT[key][1] if key in INERT else "base"
    if scenario is None:
        return  # inert in every run here, for the reason given
    cfg = composed(SCENARIOS[scenario])
    value = dict(numeric_leaves(cfg, "cfg"))[f"cfg.{key}"]
    digest = perturbed_digest(cfg, key, value, tmp_path / "perturbed.mcap")
    if key in FIXED:
        assert digest is None, f"{key} runs with a value other than {value}"
        return
    assert digest is not None, f"{key} = {value}: no other value runs"
    assert digest != scenario_digest(scenario, tmp_path), (
        f"{key}: {value} and its perturbation give the same {scenario} log"
    )


def test_every_listed_key_is_a_shipped_setting() -> None:
    keys = set(leaf_keys()) | {k for k in FIXED}
    assert set(INERT) <= keys and set(FIXED) <= keys and set(PERTURB) <= keys


# backend=serial's own keys act only in a run on the robot or its stand-in, never in the sim
# runs above: tests/test_serial_backend.py shows each acting, in the test named.
SERIAL_ONLY = {
    "backend.connect_timeout_s": "test_each_serial_setting_reaches_the_session",
    "backend.connect_attempts": "test_each_serial_setting_reaches_the_session",
    "backend.max_robot_resets": "test_one_reset_too_many_ends_the_run_robot_reset",
    "backend.retry_delay_s": "test_the_retry_delay_spaces_the_attempts_to_open",
    "backend.standin_speed": "test_the_stand_ins_speed_sets_both_clocks",
}


def test_the_serial_backends_keys_are_shown_acting_by_its_tests() -> None:
    import test_serial_backend

    backend_keys = dict(numeric_leaves(composed(BASE).backend, "backend"))
    for key, test in SERIAL_ONLY.items():
        assert key in backend_keys, key
        assert callable(getattr(test_serial_backend, test, None)), test
