"""A sensitivity design over the assumed model values (conf/assumptions): one at a time (OAT:
each value at its low and its high end, the others nominal) and Morris's elementary-effects
trajectories (SALib), as lists of config overrides, one list per design point.

Values are varied in a design space: the value itself (``scale: linear``) or its log10
(``scale: log``); an integer key gets its value rounded, the design keeps the exact grid.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mazebot_lab.config.schema import AssumptionEntry
from mazebot_lab.errors import ConfigError

DESIGN_FILE = "design.json"
METHODS = ("oat", "morris")
SCALES = ("linear", "log")


@dataclass(frozen=True)
class Assumption:
    """An assumed value in use in this config: where it is, its nominal and its range."""

    key: str
    nominal: float
    low: float
    high: float
    scale: str = "linear"
    integer: bool = False
    tied: tuple[str, ...] = ()
    tied_negated: tuple[str, ...] = ()
    fitted_to: str | None = None
    group: str = ""

    def to_design(self, value: float) -> float:
        return math.log10(value) if self.scale == "log" else value

    def from_design(self, x: float) -> float:
        value = 10.0**x if self.scale == "log" else x
        return float(round(value)) if self.integer else value

    @property
    def design_bounds(self) -> tuple[float, float]:
        return (self.to_design(self.low), self.to_design(self.high))

    def overrides(self, value: float) -> list[str]:
        text = _text(value, self.integer)
        negated = _text(-value, self.integer)
        return (
            [f"{self.key}={text}"]
            + [f"{k}={text}" for k in self.tied]
            + [f"{k}={negated}" for k in self.tied_negated]
        )


def _text(value: float, integer: bool) -> str:
    return str(int(value)) if integer else repr(float(value))


def applies(entry: AssumptionEntry, lookup: Callable[[str], Any]) -> bool:
    """Whether every ``key=value`` of the entry's ``when`` holds in the config."""
    for condition in entry.when:
        key, sep, value = condition.partition("=")
        if not sep:
            raise ConfigError(f"assumption {entry.key}: when '{condition}' is not key=value")
        if str(lookup(key)) != value:
            return False
    return True


def resolve(entries: Sequence[AssumptionEntry], lookup: Callable[[str], Any]) -> list[Assumption]:
    """The entries in use in a config (``lookup(key)`` reads it; None: no such key), each
    with its nominal value from the config. Raises ConfigError naming a bad entry."""
    out: list[Assumption] = []
    seen: set[str] = set()
    for entry in entries:
        if not applies(entry, lookup):
            continue
        nominal = lookup(entry.key)
        where = f"assumption {entry.key}"
        if isinstance(nominal, bool) or not isinstance(nominal, int | float):
            raise ConfigError(f"{where}: the config's value {nominal!r} is not a number")
        if entry.scale not in SCALES:
            raise ConfigError(f"{where}: scale '{entry.scale}' is not one of {', '.join(SCALES)}")
        if not entry.low < entry.high:
            raise ConfigError(f"{where}: low {entry.low} must be below high {entry.high}")
        if not entry.low <= nominal <= entry.high:
            raise ConfigError(f"{where}: nominal {nominal} is outside [{entry.low}, {entry.high}]")
        if entry.scale == "log" and entry.low <= 0:
            raise ConfigError(f"{where}: a log scale needs a positive low, not {entry.low}")
        if entry.key in seen:
            raise ConfigError(f"{where}: listed twice for this config")
        seen.add(entry.key)
        for tied in (*entry.tied, *entry.tied_negated):
            if lookup(tied) is None:
                raise ConfigError(f"{where}: tied key '{tied}' is not in the config")
        out.append(
            Assumption(
                key=entry.key,
                nominal=float(nominal),
                low=float(entry.low),
                high=float(entry.high),
                scale=entry.scale,
                integer=isinstance(nominal, int),
                tied=tuple(entry.tied),
                tied_negated=tuple(entry.tied_negated),
                fitted_to=entry.fitted_to,
                group=entry.group or entry.key,
            )
        )
    return out


@dataclass(frozen=True)
class DesignPoint:
    """One set of assumption values: the nominal, an OAT end or a step of a Morris trajectory."""

    point: int
    method: str  # nominal | oat | morris
    values: dict[str, float]
    x: list[float]  # the values in design space, in the assumptions' order
    trajectory: int | None = None
    varied: str | None = None  # oat: the key at its end
    level: str | None = None  # oat: low | high


def _point(
    assumptions: Sequence[Assumption], x: Sequence[float], point: int, method: str, **kw: Any
) -> DesignPoint:
    values = {a.key: a.from_design(float(v)) for a, v in zip(assumptions, x, strict=True)}
    return DesignPoint(point, method, values, [float(v) for v in x], **kw)


def oat_points(
    assumptions: Sequence[Assumption], first: int = 0, groups: Sequence[str] = ()
) -> list[DesignPoint]:
    """The nominal, then each assumption (of ``groups``, when given) at its low and its high
    end, the others nominal."""
    nominal = [a.to_design(a.nominal) for a in assumptions]
    points = [_point(assumptions, nominal, first, "nominal")]
    for i, a in enumerate(assumptions):
        if groups and a.group not in groups:
            continue
        for level, end in (("low", a.low), ("high", a.high)):
            x = list(nominal)
            x[i] = a.to_design(end)
            points.append(
                _point(assumptions, x, first + len(points), "oat", varied=a.key, level=level)
            )
    return points


def morris_problem(assumptions: Sequence[Assumption], groups: bool = False) -> dict[str, Any]:
    """SALib's problem; with ``groups`` each step of a trajectory moves one group."""
    problem: dict[str, Any] = {
        "num_vars": len(assumptions),
        "names": [a.key for a in assumptions],
        "bounds": [list(a.design_bounds) for a in assumptions],
    }
    if groups:
        problem["groups"] = [a.group for a in assumptions]
    return problem


def morris_factors(assumptions: Sequence[Assumption], groups: bool = False) -> list[str]:
    """What one Morris step moves: an assumption, or a group (in first-seen order)."""
    names = [a.group if groups else a.key for a in assumptions]
    return list(dict.fromkeys(names))


def morris_points(
    assumptions: Sequence[Assumption],
    trajectories: int,
    levels: int,
    seed: int,
    first: int = 0,
    groups: bool = False,
) -> list[DesignPoint]:
    """Morris's design (SALib): ``trajectories`` trajectories on a grid of ``levels`` levels
    per assumption, each step changing one assumption (or one group: ``groups``)."""
    from SALib.sample import morris  # type: ignore[import-untyped]  # no stubs

    if trajectories < 2:
        raise ConfigError(f"trajectories {trajectories} must be at least 2 for Morris's method")
    if levels < 2 or levels % 2:
        raise ConfigError(f"levels {levels} must be an even number of at least 2")
    sample = morris.sample(
        morris_problem(assumptions, groups), N=trajectories, num_levels=levels, seed=seed
    )
    steps = len(morris_factors(assumptions, groups)) + 1
    return [
        _point(assumptions, row, first + i, "morris", trajectory=i // steps)
        for i, row in enumerate(np.asarray(sample, dtype=float))
    ]


@dataclass
class Design:
    """The design points and, per job, its point and the other (cartesian) overrides."""

    assumptions: list[Assumption]
    points: list[DesignPoint]
    cartesian: list[list[str]]
    levels: int = 4
    trajectories: int = 0
    seed: int = 0
    groups: bool = False  # Morris moved groups
    jobs: list[dict[str, int]] = field(default_factory=list)

    def job_overrides(self) -> list[list[str]]:
        """Every job's overrides, point by point, each point under every cartesian choice."""
        by_key = {a.key: a for a in self.assumptions}
        out: list[list[str]] = []
        self.jobs = []
        for p in self.points:
            values = [o for key, v in p.values.items() for o in by_key[key].overrides(v)]
            for c, cart in enumerate(self.cartesian):
                self.jobs.append({"job": len(out), "point": p.point, "cartesian": c})
                out.append([*cart, *values])
        return out

    def write(self, sweep_dir: Path) -> Path:
        sweep_dir.mkdir(parents=True, exist_ok=True)
        path = sweep_dir / DESIGN_FILE
        body = {
            "assumptions": [asdict(a) for a in self.assumptions],
            "levels": self.levels,
            "trajectories": self.trajectories,
            "seed": self.seed,
            "groups": self.groups,
            "points": [asdict(p) for p in self.points],
            "cartesian": self.cartesian,
            "jobs": self.jobs,
        }
        path.write_text(json.dumps(body, indent=1) + "\n")
        return path


def build_design(
    assumptions: list[Assumption],
    methods: Sequence[str],
    cartesian: list[list[str]],
    trajectories: int,
    levels: int,
    seed: int,
    groups: bool = False,
    oat_groups: Sequence[str] = (),
) -> Design:
    """OAT and/or Morris points (in that order) crossed with the cartesian overrides; OAT
    over the assumptions of ``oat_groups`` only, when given."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods:
        raise ConfigError(f"methods {list(methods)} must be some of {', '.join(METHODS)}")
    if not assumptions:
        raise ConfigError("no assumption applies to this config (conf/assumptions)")
    keys = {k for a in assumptions for k in (a.key, *a.tied, *a.tied_negated)}
    for cart in cartesian:
        for override in cart:
            key = override.split("=", 1)[0].lstrip("+~")
            if key in keys:
                raise ConfigError(f"'{override}': {key} is an assumption the design varies")
    unknown_groups = sorted(set(oat_groups) - {a.group for a in assumptions})
    if unknown_groups:
        known = ", ".join(dict.fromkeys(a.group for a in assumptions))
        raise ConfigError(f"oat_groups {unknown_groups} are not groups in use (known: {known})")
    points: list[DesignPoint] = []
    if "oat" in methods:
        points += oat_points(assumptions, groups=oat_groups)
    if "morris" in methods:
        points += morris_points(
            assumptions, trajectories, levels, seed, first=len(points), groups=groups
        )
    return Design(
        assumptions,
        points,
        cartesian,
        levels=levels,
        trajectories=trajectories if "morris" in methods else 0,
        seed=seed,
        groups=groups,
    )
