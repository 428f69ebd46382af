"""The link's settings from the run config: the host end's times, the robot end's params."""

from __future__ import annotations

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.link.host_link import HostTiming
from mazebot_lab.link.robot_link import RobotLinkParams
from mazebot_lab.link.tables_hash import tables_hash
from mazebot_lab.robot.params import ControllerParams


def tx_budget(cfg: RunConfig) -> int:
    """Bytes the robot may send in a control tick: ``backend.link.tx_budget``, or what the
    baud rate carries in one tick (10 bits a byte)."""
    if cfg.backend.link.tx_budget:
        return cfg.backend.link.tx_budget
    return int(cfg.backend.baudrate / 10 / cfg.controller.loop_rate_hz)


def host_timing(cfg: RunConfig) -> HostTiming:
    link = cfg.backend.link
    return HostTiming(
        resend_s=link.resend_s,
        max_resends=link.max_resends,
        heartbeat_s=link.heartbeat_s,
        silence_s=link.silence_s,
    )


def _ms(seconds: float) -> int:
    return min(round(seconds * 1000), 65535)


def robot_link_params(cfg: RunConfig, params: ControllerParams) -> RobotLinkParams:
    link = cfg.backend.link
    return RobotLinkParams(
        tables_hash=tables_hash(params),
        watchdog_ms=_ms(link.watchdog_s),
        telemetry_every=link.telemetry_every,
        tx_budget=min(tx_budget(cfg), 65535),
        heartbeat_ms=_ms(link.heartbeat_s),
        resend_ms=_ms(link.resend_s),
        max_resends=link.max_resends,
    )


def describe(cfg: RunConfig) -> str:
    """The link's settings in words, for the log (how telemetry is thinned)."""
    link = cfg.backend.link
    every = link.telemetry_every
    rate = "no telemetry" if not every else f"telemetry every {every} ticks"
    return (
        f"{cfg.backend.baudrate} baud, {tx_budget(cfg)} bytes a tick; {rate}, deferred when "
        f"the robot's send buffer would exceed that; latency {link.latency_s:g} s, loss "
        f"{link.loss_rate:g} of frames, corruption {link.corruption_rate:g} of bytes"
    )
