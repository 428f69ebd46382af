"""Every option of every config group composes against its schema and builds."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import pytest
from composed import compose_run
from omegaconf.errors import ValidationError

from mazebot_lab.config.build import config_errors, one_line
from mazebot_lab.config.ranges import RANGES, value_at
from mazebot_lab.config.schema import GROUPS, RunConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.maze.load import load_maze
from mazebot_lab.robot.tables import ControlTables

CONF = Path(__file__).resolve().parents[1] / "conf"


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def test_every_group_of_the_design_has_options() -> None:
    for group in GROUPS:
        assert options(group), f"conf/{group}/ has no option files"


@pytest.mark.parametrize(
    "group,option", [(g, o) for g in GROUPS for o in options(g) if (g, o) != ("maze", "file")]
)
def test_every_option_composes_and_builds(group: str, option: str) -> None:
    overrides = [f"{group}={option}"]
    if group == "planner" and option == "student":
        overrides.append("planner.entry=tests/data/planners/good.py:plan")
    if group == "backend" and option == "replay":
        overrides.append("backend.log=run.mcap")
    cfg = compose_run(overrides)
    assert isinstance(cfg, RunConfig)
    assert isinstance(getattr(cfg, group), GROUPS[group])
    # build what the group describes
    maze = load_maze(cfg.maze, CONF.parent, cfg.camera)
    maze.validate()
    tables = ControlTables.from_config(cfg.controller)
    assert tables is not None


def test_maze_file_option_needs_a_path() -> None:
    cfg = compose_run(["maze=file"])
    with pytest.raises(ConfigError, match=r"maze\.path"):
        load_maze(cfg.maze, CONF.parent, cfg.camera)


def test_unknown_key_fails_at_composition_with_a_suggestion() -> None:
    with pytest.raises(Exception) as info:
        compose_run(["maze.staart=[0,0]"])
    message = one_line(info.value)
    assert "staart" in message and "did you mean 'start'" in message


def test_wrong_type_fails_at_composition() -> None:
    with pytest.raises(Exception) as info:
        compose_run(["seed=abc"])
    assert isinstance(info.value.__cause__, ValidationError) or "abc" in str(info.value)


def test_a_misspelt_key_in_an_option_file_fails(tmp_path: Path) -> None:
    # the schema is strict: a misspelt key in a user's YAML option is an error, not ignored
    (tmp_path / "controller").mkdir()
    (tmp_path / "controller" / "mine.yaml").write_text(
        "defaults:\n  - paper\n  - _self_\nfront_stop: 50\n"
    )
    with pytest.raises(Exception) as info:
        compose_run([f"hydra.searchpath=[file://{tmp_path}]", "controller=mine"])
    assert "front_stop" in one_line(info.value)
    assert "did you mean 'front_stop_us'" in one_line(info.value)


def test_bad_heading_names_the_value() -> None:
    with pytest.raises(Exception) as info:
        compose_run(["task.heading=Q"])
    assert "Q" in one_line(info.value)


def test_bad_choice_names_the_value_and_the_nearest() -> None:
    # an Enum field: composition itself refuses the value
    with pytest.raises(config_errors()) as info:
        compose_run(["sensors.reflectance.mode=on_and_of"])
    message = one_line(info.value)
    assert "Invalid value 'on_and_of', expected one of [on, on_and_off]" in message
    assert "sensors.reflectance.mode" in message
    assert message.endswith("(did you mean 'on_and_off'?)")


def test_every_range_names_a_numeric_schema_key() -> None:
    cfg = compose_run([])
    for key in RANGES:
        assert isinstance(value_at(cfg, key), (int, float, type(None))), key


def test_a_value_outside_its_range_names_key_value_and_range() -> None:
    with pytest.raises(ConfigError) as info:
        compose_run(["sensors.encoders.slip=1.0"])
    assert str(info.value) == "sensors.encoders.slip=1.0 is outside its range [0, 1)"


def test_inconsistent_table4_bins_are_rejected() -> None:
    cfg = compose_run(["controller.linear.td_left_bins_us=[[0,38],[40,80],[81,150],[151,2000]]"])
    with pytest.raises(ConfigError, match="39"):
        ControlTables.from_config(cfg.controller)


def test_duty_out_of_range_is_rejected() -> None:
    cfg = compose_run(["controller.linear.duty.KD=[300,90]"])
    with pytest.raises(ConfigError, match="300"):
        ControlTables.from_config(cfg.controller)


def test_controller_holds_the_papers_tables() -> None:
    cfg = compose_run([])
    c = cfg.controller
    assert [t.pulses for t in c.spot_turns] == [[0, 0], [6, 6], [6, 6], [13, 13], [0, 0]]
    assert [t.dir for t in c.spot_turns] == [[1, 1], [0, 1], [1, 0], [0, 1], [1, 1]]
    assert c.linear.duty == {"KD": [90, 90], "TL": [50, 120], "TR": [120, 50]}
    assert c.linear.table[3] == ["TL", "KD", "TR", "KD"]
    assert (c.front_stop_us, c.entrance_pulses, c.plan_request_body_fraction) == (60, 15, 0.5)
    assert c.border.y_threshold_uT == -300
    assert (c.border.post_left_us, c.border.post_right_us) == ([0, 38], [0, 39])


def test_a_worker_processs_traceback_is_left_out_of_the_one_line_message() -> None:
    remote = RuntimeError('\n"""\nTraceback (most recent call last):\n  File "x.py"\nKeyError\n"""')
    try:
        raise ValueError("In 'maze/lab3': Key 'colour' not in 'MazeConfig'") from remote
    except ValueError as exc:
        message = one_line(exc)
    assert message.startswith("In 'maze/lab3': Key 'colour' not in 'MazeConfig'")
    assert "Traceback" not in message and "x.py" not in message


# The groups whose options give the paper's tables, thresholds and model values: none of
# their fields has a value in the schema (a nested group is built from its own fields).
# The backends' settings too (conf/backend/common/run.yaml and each backend's own).
MODEL_GROUPS = (
    "robot", "sensors", "lighting", "landmarks", "controller", "localization", "camera",
    "backend",
)  # fmt: skip


def schema_classes(cls: type) -> list[type]:
    """``cls`` and every dataclass its fields hold (directly, optionally or as list items)."""
    found = [cls]
    for hint in typing.get_type_hints(cls).values():
        for inner in [*typing.get_args(hint), hint]:
            if isinstance(inner, type) and dataclasses.is_dataclass(inner) and inner not in found:
                found += [c for c in schema_classes(inner) if c not in found]
    return found


def test_the_yaml_is_the_only_source_of_the_papers_values() -> None:
    """Tables, thresholds and model values have no default in the schema: the YAML under
    conf/ gives every one of them."""
    from omegaconf import MISSING

    classes = {c for group in MODEL_GROUPS for c in schema_classes(GROUPS[group])}
    assert {c.__name__ for c in classes} >= {
        "RobotConfig", "SensorMount", "MotorConfig", "EncoderConfig", "CameraConfig",
        "Table3Config", "Table3Row", "LocalizationConfig", "SpotTurn", "CameraSceneConfig",
        "BackendConfig", "LinkConfig",
    }  # fmt: skip
    for cls in classes:
        for f in dataclasses.fields(cls):
            if f.default is not MISSING:
                nested = f.default_factory  # a nested group: its own fields are MISSING
                assert dataclasses.is_dataclass(nested) and nested in classes, (
                    f"{cls.__name__}.{f.name} has a value of its own in the schema"
                )
    shipped = compose_run([])
    assert shipped.controller.border.y_threshold_uT == -300
    assert shipped.robot.wheel_track_m == 0.0905  # conf/robot/paper.yaml's, fitted to Table 2
    assert shipped.sensors.table3.close_gap_m == 0.025


def test_a_value_the_yaml_leaves_out_is_a_composition_error(tmp_path: Path) -> None:
    """An option file without a value the schema needs does not compose: the key is named."""
    (tmp_path / "robot").mkdir()
    shipped = (CONF / "robot" / "paper.yaml").read_text()
    lines = [line for line in shipped.splitlines() if not line.startswith("mass_kg:")]
    assert len(lines) == len(shipped.splitlines()) - 1
    (tmp_path / "robot" / "no_mass.yaml").write_text("\n".join(lines) + "\n")
    with pytest.raises(config_errors(), match=r"missing mandatory value: mass_kg") as caught:
        compose_run([f"hydra.searchpath=[file://{tmp_path}]", "robot=no_mass"])
    assert "robot.mass_kg" in one_line(caught.value)


@pytest.mark.parametrize(
    "override,needle",
    [
        ("sensors.table3.rows.0.td_left_us=[50,10]", r"rows\[0\]\.td_left_us=\[50, 10\]"),
        ("sensors.table3.rows.1.position=RL", r"rows\[1\]: a second row for partitions"),
        ("sensors.table3.rows.2.partitions=[0,2]", r"rows\[2\]\.partitions=\[0, 2\]"),
        ("sensors.table3.close_gap_m=0", r"close_gap_m=0\.0 is outside"),
    ],
)
def test_a_broken_table3_is_refused_naming_the_row(override: str, needle: str) -> None:
    with pytest.raises(ConfigError, match=needle):
        compose_run([override])
