"""Border detection (section 6.3): y_and_posts (this paper) and y_and_z (2016)."""

from __future__ import annotations

import dataclasses

import pytest
from test_tables import paper_run_config, paper_tables

from mazebot_lab.config.schema import LocalizationConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.robot.controller import pulse_length_m
from mazebot_lab.robot.localization import BorderDetector
from mazebot_lab.sim.frames import SensorFrame

POSTS = (10, 12)  # both side sensors between the border's posts
MIDDLE = (60, 60)  # side partitions at the middle of a cell


def frame(y_uT: float, side: tuple[int, int], z_uT: float = -45.0) -> SensorFrame:
    return SensorFrame(
        t_s=0.0,
        td_us=(500, 500, side[0], side[1]),
        mag_uT=(0.0, y_uT, z_uT),
        enc_left=0,
        enc_right=0,
    )


def detector(strategy: str, min_pulses: int = 0) -> BorderDetector:
    localization = LocalizationConfig(strategy=strategy, min_pulses_between_borders=min_pulses)
    return BorderDetector.from_config(paper_tables().border, localization)


@pytest.mark.parametrize(
    "y_uT,side,border",
    [
        (-350.0, POSTS, True),
        (-301.0, (38, 39), True),  # the post intervals' upper edges
        (-300.0, POSTS, False),  # y must fall below -300
        (-350.0, (39, 12), False),  # left sensor off the post interval
        (-350.0, (10, 40), False),  # right sensor off the post interval
        (-350.0, MIDDLE, False),  # a landmark but no posts
        (20.0, POSTS, False),  # posts but no landmark
    ],
)
def test_the_border_is_detected_only_when_y_is_below_minus_300_and_both_sides_see_posts(
    y_uT: float, side: tuple[int, int], border: bool
) -> None:
    assert detector("y_and_posts").detect(frame(y_uT, side), 10) is border


def test_y_and_posts_ignores_a_z_spike() -> None:
    assert not detector("y_and_posts").detect(frame(20.0, MIDDLE, z_uT=400.0), 10)


def test_y_and_z_fires_on_a_z_spike_alone() -> None:
    # The metal parts of the maze: a z signal far from any landmark, no posts in sight.
    assert detector("y_and_z").detect(frame(20.0, (2000, 2000), z_uT=400.0), 10)


def test_y_and_z_fires_on_y_alone_and_not_without_either() -> None:
    assert detector("y_and_z").detect(frame(-350.0, (2000, 2000)), 10)
    assert not detector("y_and_z").detect(frame(20.0, POSTS, z_uT=150.0), 10)


def test_no_border_before_the_debounce_pulses_since_the_exit_began() -> None:
    debounced = detector("y_and_posts", min_pulses=2)
    border = frame(-350.0, POSTS)
    assert not debounced.detect(border, 3)  # 1.5 pulses on average
    assert debounced.detect(border, 4)


def test_the_shipped_debounce_does_not_suppress_a_real_border() -> None:
    # From a cell centre the side sensors (x = 4.0 cm) are 9.2 - 4.0 = 5.2 cm from the border.
    config = paper_run_config()
    sensors_to_border_pulses = (0.092 - 0.040) / pulse_length_m(config.robot)
    assert config.localization.min_pulses_between_borders < sensors_to_border_pulses - 1
    for strategy in ("y_and_posts", "y_and_z"):
        loaded = dataclasses.replace(config.localization, strategy=strategy)
        assert BorderDetector.from_config(paper_tables().border, loaded).min_pulses == 2


def test_an_unknown_strategy_is_refused_by_name() -> None:
    with pytest.raises(ConfigError, match="'y_and_x' is not one of y_and_posts, y_and_z"):
        detector("y_and_x")


def test_a_negative_debounce_is_refused() -> None:
    with pytest.raises(ConfigError, match="min_pulses_between_borders -1"):
        detector("y_and_posts", min_pulses=-1)
