"""The config's YAML for the log's metadata (config.build.to_yaml): written a top-level key at
a time, each key's text kept by its value, it is the whole config's text, first time and
every time after, whatever runs came before in the process."""

from __future__ import annotations

import pytest
import yaml
from composed import compose_run, every_group_option

from mazebot_lab.config import build

# every option of every config group a run picks, and runs that differ in a value or two
CHOICES = [
    *every_group_option(),
    ["maze=lab3", "seed=7"],
    ["maze=lab3", "seed=8", "robot.mass_kg=0.45"],
    ["maze=lab3", "seed=8", "robot.mass_kg=0.46"],
    ["maze=lab3", "sensors.reflectance.mode=on_and_off", "task.target=[2,2]"],
]


def whole_text(overrides: list[str]) -> tuple[str, str]:
    cfg = compose_run(overrides)
    return build.to_yaml(cfg), build.yaml_text(build._plain(cfg))


@pytest.mark.parametrize("overrides", CHOICES, ids=lambda o: ",".join(o))
def test_the_yaml_is_the_whole_config_s_text_first_and_later(overrides: list[str]) -> None:
    first, whole = whole_text(overrides)
    assert first == whole
    again, _ = whole_text(overrides)
    assert again == whole
    assert yaml.safe_load(again) == build._plain(compose_run(overrides))


def test_a_changed_value_is_written_anew_and_the_kept_texts_are_bounded() -> None:
    texts = [whole_text(["maze=lab3", f"seed={seed}"]) for seed in range(20)]
    assert all(ours == whole for ours, whole in texts)
    assert len({ours for ours, _ in texts}) == 20
    assert all(len(kept) <= build._KEY_TEXTS_KEPT for kept in build._KEY_TEXTS.values())
