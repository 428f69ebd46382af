"""Fuzz: command-line overrides and planner outputs, generated. A bad one is a one-line error
(config) or an invalid plan (planner), never another exception, never a hang."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterator

import pytest
from fuzz import fuzz, mutated
from hydra import compose, initialize_config_module
from hypothesis import given
from hypothesis import strategies as st

from mazebot_lab.config.build import build_run_config, config_errors, one_line
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.errors import InvalidPlanError
from mazebot_lab.maze.model import Maze
from mazebot_lab.planning.protocol import decode_reply
from mazebot_lab.planning.validate import validate_plan


def schema_keys(cls: type, prefix: str = "") -> Iterator[str]:
    """Every dotted key of the run schema."""
    for f in dataclasses.fields(cls):
        key = f"{prefix}{f.name}"
        default = f.default_factory() if callable(f.default_factory) else f.default
        if dataclasses.is_dataclass(default):
            yield from schema_keys(type(default), f"{key}.")
        else:
            yield key


KEYS = sorted(schema_keys(RunConfig))
# What Hydra raises for some malformed overrides besides its own errors ('maze=0': "Config
# group override must be a string or a list"); app.main reports them as bad input.
COMPOSE_ERRORS = (ValueError, TypeError)
GROUPS = ["maze", "lighting", "sensors", "planner", "backend", "controller", "experiment"]
values = st.one_of(
    st.integers(-(10**12), 10**12).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(str),
    st.sampled_from(["true", "false", "null", "[]", "[1,2]", "{}", "on", "lab3", "''", "abc"]),
    st.text(alphabet="abc019_-.,[]{}:= '\"$", max_size=12),
)
overrides = st.tuples(
    st.sampled_from(["", "", "+", "++", "~"]),
    st.one_of(st.sampled_from(KEYS), st.sampled_from(GROUPS), st.text("abcxyz_.", min_size=1)),
    values,
).map(lambda t: f"{t[0]}{t[1]}={t[2]}")


@pytest.fixture(scope="module")
def hydra_context() -> Iterator[None]:
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        yield


@fuzz(40)
@given(args=st.lists(overrides, min_size=1, max_size=3))
def test_any_overrides_build_or_give_one_error_line(hydra_context: None, args: list[str]) -> None:
    try:
        # composing runs before the task: the command line takes any error here for bad input
        composed = compose("config", overrides=["dry_run=true", *args])
        cfg = build_run_config(composed)
    except (*COMPOSE_ERRORS, *config_errors()) as exc:
        message = one_line(exc)
        assert message and "\n" not in message
        assert "Traceback" not in message
    else:
        assert isinstance(cfg, RunConfig)


MAZE = Maze.empty(4, 3)
json_values = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(-(2**70), 2**70),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=8),
    ),
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=4), inner),
    max_leaves=20,
)


@fuzz(150)
@given(output=st.one_of(json_values, st.lists(st.integers(-3, 14), max_size=14)))
def test_any_planner_output_is_a_path_or_an_invalid_plan(output: object) -> None:
    try:
        cells = validate_plan(output, MAZE, (0, 0), (3, 2))
    except InvalidPlanError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert cells[0] == (0, 0) and cells[-1] == (3, 2)


@fuzz(150)
@given(data=st.data())
def test_any_reply_of_a_planner_program_is_a_path_or_an_invalid_plan(data: st.DataObject) -> None:
    good = json.dumps({"path": [0, 1, 2, 3, 7, 11]}).encode()
    reply = data.draw(
        st.one_of(
            mutated(good),
            st.binary(max_size=300),
            json_values.map(lambda v: json.dumps({"path": v}).encode()),
        )
    )
    try:
        cells = validate_plan(decode_reply(reply), MAZE, (0, 0), (3, 2))
    except InvalidPlanError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert cells[-1] == (3, 2)
