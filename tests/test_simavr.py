"""backend=simavr: the firmware's .elf on the emulated ATmega328P, its pins driven by the
simulated world (firmware/simavr/harness.c, mazebot_lab/backends/simavr.py).

The harness tests drive the pins with set values and read back what the firmware made of
them from its RAM; the run tests drive lab1 and compare the log with the same run on the sim
backend with the firmware's control core (controller.implementation=firmware)."""

from __future__ import annotations

import ctypes
import json
import math
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest
from composed import compose_run
from subprocesses import clean_env, python_m

from mazebot_lab.backends import simavr as simavr_backend
from mazebot_lab.backends import simavr_harness
from mazebot_lab.backends.serial import expected_identity
from mazebot_lab.backends.simavr import (
    FRAME_SYMBOL,
    OUTPUT_SYMBOL,
    TICK_END_SYMBOL,
    AvrFrame,
    AvrOutput,
    tick_output,
)
from mazebot_lab.backends.simavr_harness import (
    F_CPU_HZ,
    Harness,
    SimavrUnavailable,
    build_firmware,
    unavailable_reason,
)
from mazebot_lab.config.build import one_line
from mazebot_lab.link.host_link import HostLink, HostTiming
from mazebot_lab.link.messages import Plan, Telemetry
from mazebot_lab.logs.loader import load_log
from mazebot_lab.robot.tables import ControlTables
from mazebot_lab.runner import run

REASON = unavailable_reason()
needs_simavr = pytest.mark.skipif(REASON is not None, reason=f"backend=simavr: {REASON}")
ROOT = Path(__file__).resolve().parents[1]
TICK_S = 0.05


class Probe:
    """A harness whose firmware's ticks are collected: (frame, output) at each tick's end."""

    def __init__(self, harness: Harness) -> None:
        self.harness = harness
        self.frames: list[tuple[float, AvrFrame, AvrOutput]] = []
        frame_at = harness.symbol(FRAME_SYMBOL)
        output_at = harness.symbol(OUTPUT_SYMBOL)

        def at_tick(cycle: int, _probe: int) -> None:
            frame = AvrFrame.from_buffer_copy(harness.read_ram(frame_at, ctypes.sizeof(AvrFrame)))
            out = AvrOutput.from_buffer_copy(harness.read_ram(output_at, ctypes.sizeof(AvrOutput)))
            self.frames.append((cycle / F_CPU_HZ, frame, out))

        harness.on_probe(at_tick)
        harness.add_probe(harness.symbol(TICK_END_SYMBOL))

    def run_s(self, t_s: float) -> None:
        self.harness.run(self.harness.cycle + round(t_s * F_CPU_HZ))


@pytest.fixture(scope="module")
def firmware() -> tuple[Path, Path]:
    if REASON is not None:
        pytest.skip(f"backend=simavr: {REASON}")
    return build_firmware(compose_run(["maze=lab1"]))


@pytest.fixture
def probe(firmware: tuple[Path, Path]) -> Iterator[Probe]:
    harness = Harness(*firmware)
    harness.set_encoders(100.0, 0.0, 0.0)
    yield Probe(harness)
    harness.close()


def test_a_missing_tool_is_one_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    real_which = shutil.which
    monkeypatch.setattr(
        simavr_harness.shutil, "which", lambda t: None if t == "avr-gcc" else real_which(t)
    )
    with pytest.raises(SimavrUnavailable) as error:
        build_firmware(compose_run(["maze=lab1"]))
    message = one_line(error.value)
    assert "avr-gcc is not on the PATH" in message and "gcc-avr" in message
    assert "\n" not in message


@needs_simavr
def test_the_struct_layouts_match_the_avr_build(firmware: tuple[Path, Path]) -> None:
    """avr-nm's sizes of the firmware's frame and tick output are the ctypes mirrors'."""
    _, elf = firmware
    listing = subprocess.run(
        ["avr-nm", "-S", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    sizes = {line.split()[-1]: int(line.split()[1], 16) for line in listing.splitlines()
             if len(line.split()) == 4}  # fmt: skip
    assert sizes[FRAME_SYMBOL] == ctypes.sizeof(AvrFrame) == 22
    assert sizes[OUTPUT_SYMBOL] == ctypes.sizeof(AvrOutput) == 246


@needs_simavr
def test_the_firmware_ticks_at_20_hz_and_reads_each_sensor_once_a_tick(probe: Probe) -> None:
    probe.run_s(2.0)
    times = [t for t, _, _ in probe.frames]
    assert 39 <= len(times) <= 41
    gaps = pd.Series(times).diff().dropna()
    assert gaps.between(TICK_S - 0.001, TICK_S + 0.001).all(), gaps.describe()
    counters = probe.harness.counters()
    assert abs(counters["qtr_reads"] - len(times)) <= 1
    assert abs(counters["mag_samples"] - len(times)) <= 1


@needs_simavr
@pytest.mark.parametrize("td_us", [(0.0, 40.0, 130.0, 600.0), (900.0, 1500.0, 9.0, 1999.0)])
def test_the_qtr_lines_fall_when_the_model_says(probe: Probe, td_us: tuple[float, ...]) -> None:
    """The firmware's td is the model's within its clock's 4 us ticks and its timing loop's
    passes (about 6 us, more for the pass that polls the encoders and the timer 0 interrupt).
    Over 60 random sets of four td: mean -5.6 us, sd 7.9 us, from -18.6 to +21.8 us; a
    partition reads about 15 us per cm."""
    probe.harness.on_qtr(lambda _cycle, emitters: (td_us[0], td_us[1], td_us[2], td_us[3]))
    probe.run_s(1.0)
    assert len(probe.frames) >= 19
    errors = []
    for _t, frame, _out in probe.frames[1:]:
        for want, got in zip(td_us, frame.td_us, strict=True):
            assert want - 22 <= got <= want + 24, (td_us, list(frame.td_us))
            errors.append(got - want)
    assert abs(sum(errors) / len(errors)) <= 10.0, errors


@needs_simavr
def test_a_line_that_never_falls_reads_the_timeout(probe: Probe) -> None:
    probe.harness.on_qtr(lambda _cycle, emitters: (1e5, 1e5, 50.0, 1e5))
    probe.run_s(0.5)
    _t, frame, _out = probe.frames[-1]
    assert list(frame.td_us)[:2] == [2000, 2000] and frame.td_us[3] == 2000
    assert 50 - 22 <= frame.td_us[2] <= 50 + 24


@needs_simavr
def test_the_hmc5883l_gives_the_models_field_in_whole_uT(probe: Probe) -> None:
    probe.harness.on_mag(lambda _cycle: (123.4, -456.7, 89.1))
    probe.run_s(0.5)
    _t, frame, _out = probe.frames[-1]
    # 0.43 uT a count at the firmware's gain (230 counts per gauss): within a count
    for want, got in zip((123.4, -456.7, 89.1), frame.mag_uT, strict=True):
        assert abs(got - want) <= 0.8, list(frame.mag_uT)


@needs_simavr
def test_an_axis_beyond_the_range_keeps_its_last_reading(probe: Probe) -> None:
    field = [(10.0, -300.0, 20.0)]
    probe.harness.on_mag(lambda _cycle: field[0])
    probe.run_s(0.3)
    field[0] = (10.0, -950.0, 20.0)  # past 2047 counts: the register reads overflow
    probe.run_s(0.3)
    _t, frame, _out = probe.frames[-1]
    assert list(frame.mag_uT) == [10, -300, 20]


@needs_simavr
def test_the_encoder_edges_follow_the_wheels_travel(probe: Probe) -> None:
    """Counts are rising edges of a disc with 2 divisions a count: the travel's counts."""
    per_m = 100.0  # divisions per metre (the fixture's disc)
    probe.harness.set_wheel_speeds(0.30, -0.12)  # the count has no direction
    probe.run_s(2.0)
    assert len(probe.frames) >= 39
    for t_s, frame, _out in probe.frames:
        # a rising edge at each odd division: 1, 3, 5, ... (the disc's phase is 0 here)
        left = math.floor((0.30 * t_s * per_m + 1) / 2)
        right = math.floor((0.12 * t_s * per_m + 1) / 2)
        assert left - 1 <= frame.enc_left <= left, (t_s, frame.enc_left, left)
        assert right - 1 <= frame.enc_right <= right, (t_s, frame.enc_right, right)
    assert probe.frames[-1][1].enc_left >= 29 and probe.frames[-1][1].enc_right >= 11


class Host:
    """The host end of the link (HostLink) on the harness's UART, stepped every 5 ms."""

    def __init__(self, probe: Probe) -> None:
        self.probe = probe
        self.link = HostLink(HostTiming())
        self.t_s = 0.0
        self.messages: list[object] = []
        self.last_sent_s = 0.0  # when the host last wrote bytes
        self.link.connect(0.0)

    def run_s(self, seconds: float, answer: bool = True) -> None:
        for _ in range(round(seconds / 0.005)):
            self.probe.run_s(0.005)
            self.t_s += 0.005
            data = self.probe.harness.uart_read()
            if answer:
                self.messages += self.link.feed(data, self.t_s)
                sent = self.link.poll(self.t_s)
                if sent:
                    self.probe.harness.uart_write(sent)
                    self.last_sent_s = self.t_s


@needs_simavr
def test_the_handshake_and_a_plan_over_the_uart_drive_the_motor_pins(probe: Probe) -> None:
    """The host's bytes reach the firmware at 9600 baud; it answers the handshake with the
    config's tables hash, takes the plan, and its command shows on the PWM (timer 1, pins 9
    and 10) and direction pins (12, 13)."""
    cfg = compose_run(["maze=lab1"])
    harness = probe.harness
    harness.on_qtr(lambda _cycle, emitters: (2000.0, 2000.0, 60.0, 60.0))
    probe.run_s(0.1)  # the firmware boots
    host = Host(probe)
    host.run_s(0.5)
    reply = host.link.hello
    assert reply is not None, "no handshake reply"
    expected = expected_identity(ControlTables.from_config(cfg.controller), cfg)
    assert reply.tables_hash == expected.tables_hash
    assert (reply.firmware_major, reply.firmware_minor) == expected.firmware
    host.link.send(Plan(3, (0, 0, 4)), host.t_s)
    seen = []
    for _ in range(40):
        host.run_s(TICK_S)
        seen.append(harness.motors())
    outputs = [tick_output(out) for _t, _frame, out in probe.frames]
    driving = [o for o in outputs if o.command.duty_left or o.command.duty_right]
    assert driving, "the firmware never drove"
    command = driving[0].command
    assert (command.duty_left, command.duty_right, command.dir_left, command.dir_right) in seen
    assert any(e.type == "plan_received" for o in outputs for e in o.events)
    assert any(isinstance(m, Telemetry) for m in host.messages)


@needs_simavr
def test_a_host_that_falls_silent_has_the_firmware_stop_its_motors(probe: Probe) -> None:
    """The firmware's watchdog (backend.link.watchdog_s, 2 s): the host stops answering
    while the robot drives; 2 s after the host's last bytes (give or take a tick and the
    bytes' time on the wire) the PWM pins read 0."""
    harness = probe.harness
    harness.on_qtr(lambda _cycle, emitters: (2000.0, 2000.0, 60.0, 60.0))
    probe.run_s(0.1)
    host = Host(probe)
    host.run_s(0.5)
    host.link.send(Plan(4, (0, 0, 0, 0, 0, 0, 4)), host.t_s)
    host.run_s(0.5)
    assert harness.motors()[:2] != (0, 0), "the firmware is not driving"
    silent_from = host.last_sent_s
    stopped_at = None
    while host.t_s < silent_from + 3.0:
        host.run_s(TICK_S, answer=False)
        if harness.motors()[:2] == (0, 0):
            stopped_at = host.t_s
            break
    assert stopped_at is not None, "the motors kept running with the host silent"
    assert 2.0 - TICK_S <= stopped_at - silent_from <= 2.0 + 2 * TICK_S + 0.05


def _run(tmp_path: Path, name: str, *overrides: str) -> tuple[dict[str, object], Path]:
    cfg = compose_run(["maze=lab1", *overrides])
    run_dir = tmp_path / name
    summary = run(cfg, run_dir, ROOT, show_maze=False)
    return summary.to_dict(), run_dir / "run.mcap"


def operations(log: Path) -> list[tuple[str, int]]:
    """The run's operations in order: (operation, action index), each run of ticks once, from
    the first to the last that is not idle. (A robot on the link reports from the handshake
    on, and the host stops recording once the run is over: the idle ticks before the plan and
    after the stop are in a sim run's log only.)"""
    state = load_log(log, ["/control/state"])["/control/state"]
    ops: list[tuple[str, int]] = []
    for op, index in zip(state["operation"], state["action_index"], strict=True):
        if not ops or ops[-1] != (op, int(index)):
            ops.append((op, int(index)))
    while ops and ops[0][0] == "idle":
        ops.pop(0)
    while ops and ops[-1][0] == "idle":
        ops.pop()
    return ops


def cells(log: Path) -> list[tuple[int, int]]:
    """The cells the robot's body centre passed through, in order (ground truth)."""
    pose = load_log(log, ["/truth/pose"])["/truth/pose"]
    out: list[tuple[int, int]] = []
    for x, y in zip(pose["cell_x"], pose["cell_y"], strict=True):
        if not out or out[-1] != (int(x), int(y)):
            out.append((int(x), int(y)))
    return out


def operation_starts_s(log: Path) -> list[float]:
    """When each operation of ``operations`` was first recorded."""
    state = load_log(log, ["/control/state"])["/control/state"]
    state = state[state["operation"] != "idle"]
    changed = (state["operation"] != state["operation"].shift()) | (
        state["action_index"] != state["action_index"].shift()
    )
    return list(state.index[changed])


@needs_simavr
def test_lab1_on_simavr_reaches_the_target_as_the_firmware_core_does_in_sim(
    tmp_path: Path,
) -> None:
    avr, avr_log = _run(tmp_path, "simavr", "backend=simavr")
    sim, sim_log = _run(tmp_path, "sim", "backend=sim", "controller.implementation=firmware")
    assert avr["outcome"] == sim["outcome"] == "reached_target"
    assert avr["collisions"] == 0 and avr["final_cell"] == [3, 3]
    assert cells(avr_log) == cells(sim_log)
    assert operations(avr_log) == operations(sim_log)
    # The same operations start at nearly the same times (measured: from 0.13 s later to
    # 0.62 s earlier on simavr, 22.4 s against 23.2 s over the run). On simavr /control/state
    # is the robot's telemetry (thinned to the 9600 baud link); the emulated firmware ticks on
    # its own millis(), reads the world up to one physics step old, and counts rising edges of
    # a disc of two divisions a count where the sim's model counts every change of a disc of
    # one: as many counts a turn, but a coasting wheel counts at other angles, which moves the
    # end of the settle after each spot turn by a tick or a few.
    starts = zip(operation_starts_s(avr_log), operation_starts_s(sim_log), strict=True)
    shifts = [a - b for a, b in starts]
    assert max(abs(s) for s in shifts) < 1.0, shifts
    assert abs(float(avr["sim_time_s"]) - float(sim["sim_time_s"])) < 1.5  # type: ignore[arg-type]


def _topics(log: Path) -> dict[str, pd.DataFrame]:
    topics = ["/control/state", "/sensors/reflectance", "/sensors/magnetometer",
              "/sensors/encoders", "/truth/pose", "/link"]  # fmt: skip
    return load_log(log, topics)


@needs_simavr
def test_the_same_seed_gives_the_same_log_through_the_queues_and_the_pty(
    tmp_path: Path,
) -> None:
    overrides = ("backend=simavr", "backend.max_sim_time_s=6", "seed=3")
    _, first_log = _run(tmp_path, "a", *overrides)
    _, again_log = _run(tmp_path, "b", *overrides)
    _, pty_log = _run(tmp_path, "c", *overrides, "backend.uart=pty")
    a, b, c = _topics(first_log), _topics(again_log), _topics(pty_log)
    assert len(a["/truth/pose"]) > 100 and len(a["/control/state"]) > 40
    assert len(a["/link"]) > 40
    for topic, frame in a.items():
        pd.testing.assert_frame_equal(frame, b[topic])
        pd.testing.assert_frame_equal(frame, c[topic])
    events = load_log(pty_log, ["/events"])["/events"]
    assert any(str(d).startswith("the firmware's UART is on /dev/pts/") for d in events["detail"])


@needs_simavr
def test_an_unsupported_setting_is_a_clear_error(tmp_path: Path) -> None:
    from mazebot_lab.errors import ConfigError

    with pytest.raises(ConfigError, match=r"sensors\.reflectance\.mode=on_and_off"):
        _run(tmp_path, "x", "backend=simavr", "sensors.reflectance.mode=on_and_off")
    with pytest.raises(ConfigError, match=r"backend\.physics_rate_hz 300"):
        _run(tmp_path, "y", "backend=simavr", "backend.physics_rate_hz=300")


def test_the_command_line_names_a_missing_tool_on_one_line(tmp_path: Path) -> None:
    env = {**clean_env(), "PATH": str(tmp_path)}  # no avr-gcc, no make, no cc
    done = subprocess.run(
        [sys.executable, "-m", "mazebot_lab", "maze=lab1", "backend=simavr",
         f"hydra.run.dir={tmp_path / 'run'}"],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert errors == ["error: backend=simavr: avr-gcc is not on the PATH (apt-get install "
                      "gcc-avr avr-libc)"], done.stderr  # fmt: skip
    assert "Traceback" not in done.stderr


@needs_simavr
def test_the_command_line_runs_the_firmware_and_writes_the_summary(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    done = python_m(
        "mazebot_lab", "maze=lab1", "backend=simavr", "backend.max_sim_time_s=3",
        f"hydra.run.dir={run_dir}", timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["backend"] == "simavr" and summary["implementation"] == "firmware"
    assert summary["outcome"] == "timeout" and summary["frames"] > 10
    assert summary["extra"]["link"]["firmware_ticks"] >= 55
    assert (run_dir / "run.mcap").is_file() and (run_dir / "trajectory.png").is_file()


@needs_simavr
def test_a_lossy_link_costs_resends_not_the_run(tmp_path: Path) -> None:
    """backend.link's loss and corruption act on the firmware's UART bytes as on the sim
    backend's link: frames are lost both ways, lost reliable frames are sent again, lab1 is
    still reached (15 % of the frames lost: 11 to the robot, 45 to the host, 5 resends)."""
    summary, _ = _run(
        tmp_path, "lossy", "backend=simavr", "backend.link.loss_rate=0.15",
        "backend.link.corruption_rate=0.001",
    )  # fmt: skip
    link = summary["extra"]["link"]  # type: ignore[index]
    assert summary["outcome"] == "reached_target", summary
    assert link["to_host_frames_lost"] > 20 and link["to_robot_frames_lost"] > 3
    assert link["to_host_bytes_corrupted"] + link["to_robot_bytes_corrupted"] > 0
    assert link.get("resends", 0) >= 1, link


@needs_simavr
def test_a_robot_that_resets_mid_run_is_handshaken_again_and_replanned(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The chip's reset at 6 s (lab1, between cells): the firmware starts over, the session
    sees its tick counter go back, replans from the camera's cell and sends the new plan, which
    the restarted firmware takes; the run ends with an outcome, the robot at rest."""
    step = simavr_backend.LockStep.step

    def step_with_reset(self: simavr_backend.LockStep) -> None:
        step(self)
        if self.steps == round(6.0 / self.dt_s):
            self.harness.reset()

    monkeypatch.setattr(simavr_backend.LockStep, "step", step_with_reset)
    summary, log = _run(tmp_path, "reset", "backend=simavr")
    assert summary["extra"]["link"]["robot_resets"] == 1  # type: ignore[index]
    events = load_log(log, ["/events"])["/events"]
    after = events[events.index > 6.0]
    assert after["type"].iloc[0] == "robot_reset", after
    assert "robot reset in" in " ".join(after.loc[after["type"] == "replan", "detail"])
    assert any(after["type"] == "plan_received"), after
    assert summary["outcome"] in ("reached_target", "front_stop", "lost"), summary
    pose = load_log(log, ["/truth/pose"])["/truth/pose"]
    last = pose.iloc[-10:]
    assert last["x_m"].max() - last["x_m"].min() < 0.005  # at rest at the end
    assert last["y_m"].max() - last["y_m"].min() < 0.005


@needs_simavr
def test_the_image_camera_finds_the_emulated_robot_in_simulated_time(tmp_path: Path) -> None:
    _, log = _run(
        tmp_path, "image", "backend=simavr", "sensors.camera.mode=image",
        "backend.max_sim_time_s=2",
    )  # fmt: skip
    topics = load_log(log, ["/camera/pose", "/truth/pose"])
    camera, truth = topics["/camera/pose"], topics["/truth/pose"]
    assert len(camera) >= 15
    near = pd.merge_asof(camera, truth, left_index=True, right_index=True, suffixes=("", "_t"))
    error_m = ((near["x_m"] - near["x_m_t"]) ** 2 + (near["y_m"] - near["y_m_t"]) ** 2) ** 0.5
    assert error_m.max() < 0.03, error_m.describe()
