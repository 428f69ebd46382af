"""Border detection (section 6.3): y_and_posts (this paper) and y_and_z (2016)."""

from __future__ import annotations

import dataclasses

import pytest
from composed import compose_run
from test_tables import paper_run_config, paper_tables

from mazebot_lab.config.build import config_errors, one_line
from mazebot_lab.errors import ConfigError
from mazebot_lab.firmware.params import controller_params, pulse_length_m
from mazebot_lab.robot.frames import ControlFrame, SensorFrame
from mazebot_lab.robot.localization import BorderDetector

POSTS = (10, 12)  # both side sensors between the border's posts
MIDDLE = (60, 60)  # side partitions at the middle of a cell
ROBOT = paper_run_config().robot


def frame(y_uT: float, side: tuple[int, int], z_uT: float = -45.0) -> ControlFrame:
    sensed = SensorFrame(
        t_s=0.0,
        td_us=(500, 500, side[0], side[1]),
        mag_uT=(0.0, y_uT, z_uT),
        enc_left=0,
        enc_right=0,
    )
    return ControlFrame.of(sensed)


def detector(
    strategy: str, min_pulses: int = 0, pairing: str = "within_dip", combine: str = "either"
) -> BorderDetector:
    localization = dataclasses.replace(
        paper_run_config().localization,
        strategy=strategy,  # plain strings: the detector's own checks see a bad one
        min_pulses_between_borders=min_pulses,
        post_pairing=pairing,
        combine=combine,
    )
    # Border detection alone: the heading correction (which needs within_dip) stays off.
    tables = dataclasses.replace(paper_tables(), heading_from_posts=False)
    return BorderDetector(controller_params(tables, localization, ROBOT))


def sees_border(d: BorderDetector, f: ControlFrame, pulse_sum: int = 10) -> bool:
    return d.detect(f, pulse_sum)[0]


def first_border(d: BorderDetector, frames: list[ControlFrame]) -> int | None:
    """The reading at which a run of frames shows the border (the state carried along)."""
    seen = 0
    for i, f in enumerate(frames):
        found, seen = d.detect(f, 10, seen)
        if found:
            return i
    return None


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
    for pairing in ("within_dip", "same_frame"):
        assert sees_border(detector("y_and_posts", pairing=pairing), frame(y_uT, side)) is border


def test_y_and_posts_ignores_a_z_spike() -> None:
    assert not sees_border(detector("y_and_posts"), frame(20.0, MIDDLE, z_uT=400.0))


def test_y_and_z_fires_on_a_z_spike_alone() -> None:
    # The metal parts of the maze: a z signal far from any landmark, no posts in sight.
    assert sees_border(detector("y_and_z"), frame(20.0, (2000, 2000), z_uT=400.0))


def test_y_and_z_fires_on_y_alone_and_not_without_either() -> None:
    assert sees_border(detector("y_and_z"), frame(-350.0, (2000, 2000)))
    assert not sees_border(detector("y_and_z"), frame(20.0, POSTS, z_uT=150.0))


def test_y_and_z_with_combine_both_needs_both_axes_in_one_reading() -> None:
    both = detector("y_and_z", combine="both")
    assert not sees_border(both, frame(20.0, (2000, 2000), z_uT=400.0))  # z alone
    assert not sees_border(both, frame(-350.0, (2000, 2000)))  # y alone
    assert sees_border(both, frame(-350.0, (2000, 2000), z_uT=400.0))


@pytest.mark.parametrize(
    "override,message",
    [
        ("localization.combine=any", "Invalid value 'any', expected one of [either, both]"),
        ("localization.strategy=y_and_x", "Invalid value 'y_and_x', expected one of [y_and_posts"),
        ("localization.post_pairing=together", "Invalid value 'together', expected one of"),
        ("localization.border_at=first_post", "Invalid value 'first_post', expected one of"),
        (
            "localization.min_pulses_between_borders=-1",
            "localization.min_pulses_between_borders=-1 is outside its range [0, inf)",
        ),
    ],
)
def test_a_bad_choice_or_a_negative_debounce_does_not_compose(override: str, message: str) -> None:
    # The choices are the schema's Enums and the debounce has its range: composition refuses
    # them by name, so the detector's parameters take them as they are.
    with pytest.raises((ConfigError, *config_errors())) as caught:
        compose_run(["localization=y_and_z", override])
    assert message in one_line(caught.value)


def test_no_border_before_the_debounce_pulses_since_the_exit_began() -> None:
    debounced = detector("y_and_posts", min_pulses=2)
    border = frame(-350.0, POSTS)
    assert not sees_border(debounced, border, 3)  # 1.5 pulses on average
    assert sees_border(debounced, border, 4)


def test_the_shipped_debounce_does_not_suppress_a_real_border() -> None:
    # From a cell centre the side sensors are 9.2 - 5.5 = 3.7 cm from the next border's posts,
    # and a robot that stopped past the centre may be between them as its exit begins.
    config = paper_run_config()
    side_x_m = next(m.x_m for m in config.robot.sensors if m.name == "side_left")
    sensors_to_border_pulses = (0.092 - side_x_m) / pulse_length_m(config.robot)
    assert config.localization.min_pulses_between_borders < sensors_to_border_pulses - 3
    for strategy in ("y_and_posts", "y_and_z"):
        loaded = dataclasses.replace(config.localization, strategy=strategy)
        shipped = BorderDetector(controller_params(paper_tables(), loaded, ROBOT))
        assert sees_border(shipped, frame(-500.0, (8, 4)), pulse_sum=0)


# A yawed robot passes its left post and its right post at different moments.
YAWED_CROSSING = [
    frame(-350.0, (300, 20)),  # the dip has begun; the leading right sensor sees its post
    frame(-420.0, (300, 60)),  # between the posts' glints
    frame(-380.0, (10, 60)),  # the trailing left sensor reaches its post
    frame(-200.0, (60, 60)),  # the dip is over
]


def test_within_dip_pairs_the_two_posts_seen_during_one_dip() -> None:
    assert first_border(detector("y_and_posts", pairing="within_dip"), YAWED_CROSSING) == 2


def test_same_frame_needs_both_posts_in_one_reading() -> None:
    assert first_border(detector("y_and_posts", pairing="same_frame"), YAWED_CROSSING) is None


def test_posts_seen_in_different_dips_do_not_pair() -> None:
    frames = [frame(-350.0, (300, 20)), frame(20.0, (60, 60)), frame(-350.0, (10, 60))]
    assert first_border(detector("y_and_posts"), frames) is None
