"""Replay: a log's frames and received link messages fed open-loop to a fresh controller.

The controller is rebuilt from the config the log carries (changed by dotlist overrides, say
another Table 4) and stepped once per recorded /control/state tick with that tick's sensor
frame and the host's messages the robot received at that tick. Each tick its decisions, motor
command, encoder counts since the last reset and sent messages are compared with the
recorded ones. A log cut short replays the ticks it holds whole.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from mazebot_lab.config.from_log import run_config_from_yaml
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError, TaskError
from mazebot_lab.firmware.params import params_from_config
from mazebot_lab.firmware.select import build_controller
from mazebot_lab.geometry import Cell, Heading
from mazebot_lab.host.task import resolve_task
from mazebot_lab.link.messages import (
    LINK_KINDS,
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotMessage,
    Stopped,
    from_payload,
)
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import LogReader, load_log, require_mazebot_log
from mazebot_lab.logs.topics import (
    CAMERA_POSE,
    CONTROL_STATE,
    ENCODERS,
    EVENTS,
    LINK,
    MAGNETOMETER,
    MAZE,
    META_CONFIG,
    META_GIT_COMMIT,
    REFLECTANCE,
    TOPICS,
    TRUTH_POSE,
)
from mazebot_lab.maze.model import Maze
from mazebot_lab.robot.frames import SensorFrame
from mazebot_lab.robot.supervisor import TickOutput
from mazebot_lab.summary import OUTCOMES

if TYPE_CHECKING:
    import pandas as pd

# The frames and the decisions; /link is absent when nothing crossed the link.
REQUIRED_TOPICS = (REFLECTANCE, MAGNETOMETER, ENCODERS, CONTROL_STATE)
_SENSORS = ("front_left", "front_right", "side_left", "side_right")
TD_COLUMNS = tuple(f"{n}_us" for n in _SENSORS)
TD_OFF_COLUMNS = tuple(f"{n}_off_us" for n in _SENSORS)
# What is compared each tick, in this order; the first that differs is the one reported.
STATE_FIELDS = tuple(f for f in TOPICS[CONTROL_STATE].fields if f != "t_s")  # the schema's
ENCODER_FIELDS = ("enc_left_since_reset", "enc_right_since_reset")  # /sensors/encoders left, right
OUTBOX_FIELD = "outbox"  # the robot_to_host messages sent at the tick
COMPARED_FIELDS = (*STATE_FIELDS, *ENCODER_FIELDS, OUTBOX_FIELD)

_HOST_MESSAGES: dict[str, type[HostMessage]] = {cls.kind: cls for cls in (Plan, NoChange, Resume)}
_ROBOT_MESSAGES: dict[str, type[RobotMessage]] = {
    cls.kind: cls for cls in (PlanRequest, PlanFinished, Stopped)
}


@dataclass(frozen=True)
class Divergence:
    """The first field of one tick where the replayed controller decided otherwise."""

    tick: int  # index of the /control/state message, from 0
    t_s: float  # its log time (sim time), s
    field: str  # one of COMPARED_FIELDS
    recorded: Any
    replayed: Any

    def describe(self) -> str:
        return (
            f"tick {self.tick} at t = {self.t_s:.3f} s: {self.field} "
            f"recorded {self.recorded!r}, replayed {self.replayed!r}"
        )


@dataclass(frozen=True)
class RecordedTask:
    """The recorded run's task, as the run resolved it from its config and maze, and the cell
    its last recorded pose is in (None where the log does not tell)."""

    start: Cell | None
    heading: Heading | None
    target: Cell | None
    final_cell: Cell | None


@dataclass(frozen=True)
class ReplayReport:
    """What a replay found. ``divergences`` holds one entry per differing tick."""

    path: Path
    ticks: int  # ticks replayed
    end_t_s: float  # log time (sim time) of the last tick replayed, s
    divergences: tuple[Divergence, ...]
    field_counts: dict[str, int]  # differing ticks per field
    truncated: bool  # the log ended before its footer (only its whole ticks were replayed)
    overrides: tuple[str, ...]
    recorded_outcome: str | None  # the recorded run's outcome (summary.OUTCOMES); None: unknown
    recorded_task: RecordedTask  # where the recorded run started, aimed and ended
    recorded_commit: str | None  # the git commit the log was recorded at, when known
    implementation: str  # the controller replayed: python | firmware
    config: RunConfig = field(repr=False)

    @property
    def agreed(self) -> bool:
        return not self.divergences

    @property
    def diverged_ticks(self) -> int:
        return len(self.divergences)

    @property
    def first_divergence(self) -> Divergence | None:
        return self.divergences[0] if self.divergences else None

    def summary_dict(self) -> dict[str, Any]:
        """The summary.json ``extra["replay"]`` entry (JSON-ready)."""
        first = self.first_divergence
        return {
            "agreed": self.agreed,
            "ticks": self.ticks,
            "diverged_ticks": self.diverged_ticks,
            "first_divergence": None
            if first is None
            else {
                "tick": first.tick,
                "t_s": first.t_s,
                "field": first.field,
                "recorded": _jsonable(first.recorded),
                "replayed": _jsonable(first.replayed),
            },
        }


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple):
        return [repr(m) for m in value]
    return value


def replay_log(
    path: Path | str, overrides: Sequence[str] = (), implementation: str | None = None
) -> ReplayReport:
    """Replay the log at ``path`` through a controller built from its config with
    ``overrides`` (``KEY=VALUE``) applied, as ``implementation`` (python | firmware; by
    default the one the log ran). LogError for a file that is not a mazebot_lab log
    or lacks a topic; ConfigError for a bad override."""
    path = Path(path)
    metadata = require_mazebot_log(path)
    config_yaml = metadata.get(META_CONFIG)
    if not config_yaml:
        raise LogError(f"{str(path)!r} has no {META_CONFIG!r} in its mazebot_lab metadata")
    try:
        cfg = run_config_from_yaml(config_yaml)
    except ConfigError as e:
        raise LogError(f"the config in {str(path)!r} does not fit this version: {e}") from None
    if overrides:
        cfg = run_config_from_yaml(config_yaml, overrides)
    controller = build_controller(
        params_from_config(cfg), implementation or cfg.controller.implementation
    )
    truncated = _is_truncated(path)
    topics = load_log(path, (*REQUIRED_TOPICS, LINK, EVENTS, MAZE, TRUTH_POSE, CAMERA_POSE))
    missing = [t for t in REQUIRED_TOPICS if t not in topics]
    if missing:
        state = "truncated " if truncated else ""
        raise LogError(
            f"{state}log {str(path)!r} has no {', '.join(missing)} topic"
            f"{'s' if len(missing) > 1 else ''} to replay; topics present: "
            f"{', '.join(topics) if topics else 'none'}"
        )
    ticks = _ticks(path, topics, truncated)
    divergences: list[Divergence] = []
    field_counts = dict.fromkeys(COMPARED_FIELDS, 0)
    for tick, (frame, inbox, recorded) in enumerate(ticks):
        replayed = _replayed_values(controller.step(frame, inbox))
        first: Divergence | None = None
        for name in COMPARED_FIELDS:
            if recorded[name] != replayed[name]:
                field_counts[name] += 1
                if first is None:
                    first = Divergence(tick, frame.t_s, name, recorded[name], replayed[name])
        if first is not None:
            divergences.append(first)
    return ReplayReport(
        path=path,
        ticks=len(ticks),
        end_t_s=ticks[-1][0].t_s if ticks else 0.0,
        divergences=tuple(divergences),
        field_counts={k: v for k, v in field_counts.items() if v},
        truncated=truncated,
        overrides=tuple(overrides),
        recorded_outcome=recorded_outcome(path, topics.get(EVENTS)),
        recorded_task=recorded_task(cfg, topics),
        recorded_commit=metadata.get(META_GIT_COMMIT),
        implementation=controller.implementation,
        config=cfg,
    )


def recorded_ticks(path: Path | str) -> list[Tick]:
    """(frame, inbox, recorded values) of each whole tick of the log at ``path``."""
    path = Path(path)
    require_mazebot_log(path)
    topics = load_log(path, (*REQUIRED_TOPICS, LINK))
    missing = [t for t in REQUIRED_TOPICS if t not in topics]
    if missing:
        raise LogError(f"log {str(path)!r} has no {', '.join(missing)} to replay")
    return _ticks(path, topics, _is_truncated(path))


def _is_truncated(path: Path) -> bool:
    reader = LogReader(path)
    for _ in reader.records(decode_chunks=False):
        pass
    return reader.truncated


Tick = tuple[SensorFrame, list[HostMessage], dict[str, Any]]


def _ticks(path: Path, topics: dict[str, pd.DataFrame], truncated: bool) -> list[Tick]:
    """(frame, inbox, recorded values) per whole tick, in time order."""
    state = topics[CONTROL_STATE]
    reflectance = topics[REFLECTANCE]
    magnetometer = topics[MAGNETOMETER]
    encoders = topics[ENCODERS]
    for df, topic, columns in (
        (state, CONTROL_STATE, STATE_FIELDS),
        (reflectance, REFLECTANCE, TD_COLUMNS),
        (magnetometer, MAGNETOMETER, ("x_uT", "y_uT", "z_uT")),
        (encoders, ENCODERS, ("left", "right", "left_total", "right_total")),
    ):
        absent = [c for c in columns if c not in df.columns]
        if absent and len(df):
            raise LogError(f"{topic!r} in {str(path)!r} has no field {', '.join(absent)}")
    # One reflectance, magnetometer, encoders and state message per tick, at the tick's time.
    times = state.index.intersection(reflectance.index)
    times = times.intersection(magnetometer.index).intersection(encoders.index)
    if truncated and len(reflectance):
        # The cut may fall inside the last tick's messages (its sent ones come last): only a
        # tick followed by the next tick's first reading is known whole.
        times = times[times < reflectance.index[-1]]
    for df, topic in ((state, CONTROL_STATE), (reflectance, REFLECTANCE)):
        if not df.index.is_unique:
            raise LogError(f"{topic!r} in {str(path)!r} has two messages at one log time")
    link = topics.get(LINK)
    inboxes, outboxes = ({}, {}) if link is None else _link_by_time(path, link)
    with_off = all(c in reflectance.columns for c in TD_OFF_COLUMNS)
    td = reflectance.loc[times, list(TD_COLUMNS)].to_numpy().tolist()
    td_off = reflectance.loc[times, list(TD_OFF_COLUMNS)].to_numpy().tolist() if with_off else None
    mag = magnetometer.loc[times, ["x_uT", "y_uT", "z_uT"]].to_numpy().tolist()
    enc = encoders.loc[times, ["left", "right", "left_total", "right_total"]]
    enc_rows = enc.to_numpy().tolist()
    state_rows = state.loc[times, list(STATE_FIELDS)].to_dict("records")
    out: list[Tick] = []
    for i, t_s in enumerate(times.tolist()):
        left, right, left_total, right_total = (int(v) for v in enc_rows[i])
        off = None if td_off is None else _td(td_off[i])
        frame = SensorFrame(
            t_s=t_s,
            td_us=_td(td[i]),
            mag_uT=(float(mag[i][0]), float(mag[i][1]), float(mag[i][2])),
            enc_left=left_total,
            enc_right=right_total,
            td_off_us=off,
        )
        recorded = {name: _plain(state_rows[i][name]) for name in STATE_FIELDS}
        recorded["enc_left_since_reset"] = left
        recorded["enc_right_since_reset"] = right
        recorded[OUTBOX_FIELD] = tuple(outboxes.get(t_s, ()))
        out.append((frame, inboxes.get(t_s, []), recorded))
    return out


def _td(values: list[Any]) -> tuple[int, int, int, int]:
    a, b, c, d = (int(v) for v in values)
    return a, b, c, d


def _plain(value: Any) -> Any:
    """A pandas cell as the plain value the controller returns (NaN for a null: None)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    if hasattr(value, "item"):  # numpy scalar
        return value.item()
    return value


def _link_by_time(
    path: Path, link: pd.DataFrame
) -> tuple[dict[float, list[HostMessage]], dict[float, list[RobotMessage]]]:
    """Host-to-robot messages by the time the robot received them; robot-to-host by the time
    it sent them (file order kept within a tick)."""
    inboxes: dict[float, list[HostMessage]] = {}
    outboxes: dict[float, list[RobotMessage]] = {}
    if not len(link):
        return inboxes, outboxes
    payloads = _payloads(link)
    rows = zip(link.index.tolist(), link["direction"], link["kind"], payloads, strict=True)
    for t_s, direction, kind, payload in rows:
        if kind in LINK_KINDS:
            continue  # the link's own frames: no controller input or output
        where = f"/link {kind!r} message at {t_s:.3f} s in {str(path)!r}"
        if direction == "host_to_robot":
            inboxes.setdefault(t_s, []).append(decode_message(where, kind, payload, _HOST_MESSAGES))
        elif direction == "robot_to_host":
            outboxes.setdefault(t_s, []).append(
                decode_message(where, kind, payload, _ROBOT_MESSAGES)
            )
        else:
            raise LogError(
                f"{where}: direction {direction!r} is not host_to_robot or robot_to_host"
            )
    return inboxes, outboxes


def _payloads(link: pd.DataFrame) -> list[Any]:
    """Each /link message's payload as recorded: its fields from the loader's
    ``payload_<field>`` columns (absent ones left out), else its raw text, else None."""
    import pandas as pd  # at run time only here: the module imports it for its types

    prefix = "payload_"
    names = [c for c in link.columns if c.startswith(prefix)]
    raw = link["payload"].tolist() if "payload" in link.columns else [None] * len(link)
    columns = [(c[len(prefix) :], link[c].tolist()) for c in names]
    out: list[Any] = []
    for i, text in enumerate(raw):
        fields = {
            key: _plain(values[i])
            for key, values in columns
            if isinstance(values[i], list) or not pd.isna(values[i])
        }
        out.append(fields if fields else text)
    return out


M = TypeVar("M", HostMessage, RobotMessage)


def decode_message(where: str, kind: Any, payload: Any, types: dict[str, type[M]]) -> M:
    """A /link message's kind and fields as the link message it was; LogError naming what
    is wrong (``where`` says which message)."""
    cls = types.get(kind)
    if cls is None:
        raise LogError(f"{where}: kind is not one of {', '.join(types)}")
    fields = payload if isinstance(payload, dict) else {}
    try:
        return from_payload(cls, fields)
    except (TypeError, ValueError) as e:
        raise LogError(f"{where}: bad payload {json.dumps(payload)}: {e}") from None


def _replayed_values(out: TickOutput) -> dict[str, Any]:
    return {
        "operation": out.operation,
        "action_index": out.action_index,
        "action_code": -1 if out.action_code is None else out.action_code,
        "decision": out.decision,
        "duty_left": out.command.duty_left,
        "duty_right": out.command.duty_right,
        "dir_left": out.command.dir_left,
        "dir_right": out.command.dir_right,
        "stop_left_at": out.command.stop_left_at,
        "stop_right_at": out.command.stop_right_at,
        "stop_sum_at": out.command.stop_sum_at,
        "enc_left_since_reset": out.enc_left_since_reset,
        "enc_right_since_reset": out.enc_right_since_reset,
        OUTBOX_FIELD: out.outbox,
    }


def recorded_task(cfg: RunConfig, topics: dict[str, pd.DataFrame]) -> RecordedTask:
    """Start, heading and target as the recorded run resolved them (its config and its
    /maze), and the cell of the last recorded pose (truth, else camera)."""
    start = heading = target = None
    layout = topics.get(MAZE)
    if layout is not None and len(layout):
        try:
            task = resolve_task(maze_from_layout(layout.iloc[0].to_dict()), cfg.maze, cfg.task)
        except (LogError, TaskError):
            pass  # a layout or a task this version cannot read: the fields stay unknown
        else:
            start, heading, target = task.start, task.heading, task.target
    final_cell = None
    poses = topics.get(TRUTH_POSE, topics.get(CAMERA_POSE))
    if poses is not None and len(poses) and {"cell_x", "cell_y"} <= set(poses.columns):
        last = poses.iloc[-1]
        final_cell = (int(last["cell_x"]), int(last["cell_y"]))
    return RecordedTask(start, heading, target, final_cell)


def maze_from_layout(layout: dict[str, object]) -> Maze:
    """The Maze of a /maze message."""
    goals = layout.get("goals") or []
    start = layout.get("start")
    try:
        return Maze(
            int(layout["width"]),  # type: ignore[call-overload]
            int(layout["height"]),  # type: ignore[call-overload]
            np.asarray(layout["h_walls"], dtype=bool),
            np.asarray(layout["v_walls"], dtype=bool),
            name=str(layout.get("name", "unnamed")),
            start=_cell(start) if isinstance(start, list) else None,
            goals=tuple(_cell(g) for g in goals) if isinstance(goals, list) else (),
        )
    except (KeyError, TypeError, ValueError) as e:
        raise LogError(f"the {MAZE} message is not a maze layout: {e}") from None


def _cell(pair: list[Any]) -> Cell:
    x, y = pair
    return int(x), int(y)


def recorded_outcome(path: Path, events: pd.DataFrame | None) -> str | None:
    """The recorded run's outcome: reached_target if the log has a target_reached event,
    else the outcome in the summary.json next to the log, else None: not known (a
    truncated or recovered log lacks its last second and has no summary beside it)."""
    if (
        events is not None
        and "type" in events.columns
        and (events["type"] == "target_reached").any()
    ):
        return "reached_target"
    summary_path = path.with_name("summary.json")
    try:
        outcome = json.loads(summary_path.read_text()).get("outcome")
    except (OSError, ValueError, AttributeError):
        return None
    return outcome if outcome in OUTCOMES else None
