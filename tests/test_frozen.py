"""mazebot_lab.frozen: a frozen dataclass made from C is the one its own __init__ makes."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.frozen import maker
from mazebot_lab.link.messages import Telemetry, new_telemetry
from mazebot_lab.robot.frames import ControlFrame, MotorCommand
from mazebot_lab.robot.supervisor import TickOutput


def _same(made: object, built: object) -> None:
    assert type(made) is type(built)
    assert made == built and hash(made) == hash(built) and repr(made) == repr(built)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(made, dataclasses.fields(made)[0].name, 0)  # type: ignore[arg-type]


_INT = st.integers(-(2**40), 2**40)


@given(
    td=st.tuples(_INT, _INT, _INT, _INT), mag=st.tuples(_INT, _INT, _INT), enc=st.tuples(_INT, _INT)
)
def test_a_control_frame_made_so_is_the_dataclass_s(
    td: tuple[int, int, int, int], mag: tuple[int, int, int], enc: tuple[int, int]
) -> None:
    _same(maker(ControlFrame)(td, mag, *enc), ControlFrame(td, mag, *enc))


@given(st.tuples(*[st.integers(-5, 300)] * 7))
def test_a_command_and_a_tick_output_made_so_are_the_dataclasses(values: tuple[int, ...]) -> None:
    command = MotorCommand(*values)
    assert maker(MotorCommand)(*values) == command
    fields = (command, (), "exit_cell", 3, None, "KD", values[0], values[1], ())
    _same(maker(TickOutput)(*fields), TickOutput(*fields))


_TELEMETRY_VALUES = st.tuples(
    st.integers(0, 65535),
    st.tuples(*[st.integers(0, 65535)] * 4),
    st.tuples(*[st.integers(-32768, 32767)] * 3),
    st.integers(-(2**31), 2**31 - 1),
    st.integers(-(2**31), 2**31 - 1),
    *[st.integers(0, 255)] * 2,
    st.integers(-128, 127),
    *[st.integers(0, 255)] * 3,
    *[st.integers(0, 1)] * 2,
    *[st.integers(-32768, 32767)] * 2,
    st.integers(0, 255),
)


@given(_TELEMETRY_VALUES, st.integers(0, 15), st.sampled_from([-1, 70000, 2**40, True, 1.5]))
def test_telemetry_made_so_is_checked_as_its_init_checks_it(
    values: tuple[object, ...], field: int, bad: object
) -> None:
    """``new_telemetry`` makes the message ``Telemetry(...)`` makes, and refuses what it
    refuses, with the same words."""
    _same(new_telemetry(*values), Telemetry(*values))  # type: ignore[arg-type]
    wrong = list(values)
    wrong[field] = (bad,) * len(wrong[field]) if isinstance(wrong[field], tuple) else bad  # type: ignore[arg-type]
    try:
        Telemetry(*wrong)  # type: ignore[arg-type]
    except (ValueError, TypeError) as expected:
        with pytest.raises(type(expected)) as got:
            new_telemetry(*wrong)
        assert str(got.value) == str(expected)
    else:
        assert new_telemetry(*wrong) == Telemetry(*wrong)  # type: ignore[arg-type]


def test_only_frozen_dataclasses_and_every_field() -> None:
    @dataclasses.dataclass
    class Loose:
        x: int

    with pytest.raises(TypeError, match="Loose is not a frozen dataclass"):
        maker(Loose)
    with pytest.raises(TypeError, match="not a frozen dataclass"):
        maker(int)
    with pytest.raises(TypeError, match="as many field names as values"):
        maker(MotorCommand)(90, 90, 1, 1)  # the defaults are not filled in
