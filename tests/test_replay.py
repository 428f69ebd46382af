"""Replay: a real run's log fed back to a fresh onboard controller makes every recorded
decision again; another Table 4 shows where it would have decided otherwise; bad logs
are refused with one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from composed import compose_run
from mcap.records import Channel
from mcap.writer import Writer
from omegaconf import OmegaConf
from subprocesses import python_m

from mazebot_lab.backends.replay import COMPARED_FIELDS, replay_log
from mazebot_lab.config.build import to_yaml
from mazebot_lab.config.from_log import run_config_from_yaml
from mazebot_lab.errors import ConfigError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import LogReader, RawMessage, load_log, read_metadata
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.recover import recover
from mazebot_lab.logs.topics import CONTROL_STATE, LINK, METADATA_NAME, TOPICS
from mazebot_lab.replay import main

ALL_KD = "controller.linear.table=" + "[" + ",".join(["[KD,KD,KD,KD]"] * 4) + "]"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real closed-loop run of lab1 (whatever its outcome), steered by Table 4 alone (no
    heading correction), so that every TL and TR in it is Table 4's: the tests below replace
    Table 4. (tests/test_kill_run.py replays a run of the default controller.)"""
    out = tmp_path_factory.mktemp("replay") / "lab1"
    proc = python_m(
        "mazebot_lab",
        "maze=lab1",
        "backend.max_sim_time_s=30",
        "controller.heading_from_posts=false",
        f"hydra.run.dir={out}",
    )
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def log(run_dir: Path) -> Path:
    return run_dir / "run.mcap"


def assert_one_error_line(stderr: str, *needles: str) -> None:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "Traceback" not in stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


# --------------------------------------------------------------------------- config from the log


def test_the_logged_config_comes_back_as_it_was() -> None:
    cfg = compose_run()
    cfg.seed = 7
    cfg.controller.front_stop_us = 44
    assert run_config_from_yaml(to_yaml(cfg)) == cfg


def test_a_config_logged_before_log_compression_existed_comes_back_as_zstd() -> None:
    """Logs recorded before ``backend.log_compression`` were zstd's: their config still fits,
    and says so."""
    import yaml

    cfg = compose_run()
    data = yaml.safe_load(to_yaml(cfg))
    del data["backend"]["log_compression"]
    older = run_config_from_yaml(yaml.safe_dump(data))
    assert older.backend.log_compression == "zstd"
    older.backend.log_compression = cfg.backend.log_compression
    assert older == cfg


@pytest.mark.parametrize(
    "overrides",
    [[], ["maze=lab1", "lighting=sunlight", "sensors.reflectance.mode=on_and_off"],
     ["controller=paper", "localization=y_and_z", "planner=astar", "seed=7"]],
)  # fmt: skip
def test_the_logged_config_is_omegaconfs_yaml_of_it(overrides: list[str]) -> None:
    cfg = compose_run(overrides)
    assert to_yaml(cfg) == OmegaConf.to_yaml(OmegaConf.structured(cfg))


def test_overrides_change_the_logged_config() -> None:
    cfg = run_config_from_yaml(to_yaml(compose_run()), [ALL_KD, "controller.entrance_pulses=14"])
    assert cfg.controller.linear.table == [["KD"] * 4] * 4
    assert cfg.controller.entrance_pulses == 14


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        ("controller.bogus=1", "bogus"),
        ("controller.entrance_pulses=many", "many"),
        ("backend.name=replai", "did you mean 'replay'"),
        ("controller.entrance_pulses", "not KEY=VALUE"),
    ],
)
def test_a_bad_override_names_the_bad_key_or_value(override: str, needle: str) -> None:
    with pytest.raises(ConfigError, match=needle):
        run_config_from_yaml(to_yaml(compose_run()), [override])


# --------------------------------------------------------------------------- agreement


def test_the_controller_makes_every_recorded_decision_again(log: Path, run_dir: Path) -> None:
    report = replay_log(log)
    assert report.agreed, report.first_divergence
    state = load_log(log, [CONTROL_STATE, LINK])
    assert report.ticks == len(state[CONTROL_STATE])
    assert report.ticks == json.loads((run_dir / "summary.json").read_text())["frames"]
    assert not report.truncated
    # Not vacuous: the run steered, changed operation and talked to the host both ways.
    decisions = set(state[CONTROL_STATE]["decision"].dropna())
    assert "KD" in decisions and decisions & {"TL", "TR"}
    assert state[CONTROL_STATE]["operation"].nunique() >= 3
    assert set(state[LINK]["direction"]) == {"host_to_robot", "robot_to_host"}


def test_replay_cli_exits_0_on_agreement(log: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(log)]) == 0
    assert "agreed" in capsys.readouterr().out


def test_an_all_kd_table_4_diverges_at_the_first_recorded_turn(log: Path) -> None:
    report = replay_log(log, [ALL_KD])
    decisions = load_log(log, [CONTROL_STATE])[CONTROL_STATE]["decision"].tolist()
    steered = [i for i, d in enumerate(decisions) if d in ("TL", "TR")]
    first = report.first_divergence
    assert first is not None
    assert (first.tick, first.field, first.replayed) == (steered[0], "decision", "KD")
    assert first.recorded == decisions[steered[0]]
    # Open loop: the frames are the recorded ones, so only the steering ticks differ.
    assert report.diverged_ticks == len(steered)
    assert report.field_counts == dict.fromkeys(
        ("decision", "duty_left", "duty_right"), len(steered)
    )
    assert set(report.field_counts) <= set(COMPARED_FIELDS)


def test_replay_cli_shows_the_first_divergence_and_plots_it(
    log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plot = tmp_path / "replay.png"
    assert main([str(log), "--set", ALL_KD, "--plot", str(plot)]) == 1
    out = capsys.readouterr().out
    first = replay_log(log, [ALL_KD]).first_divergence
    assert first is not None
    assert f"first divergence: tick {first.tick} at t = {first.t_s:.3f} s: decision" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_longer_entrance_diverges_on_the_operation(log: Path) -> None:
    report = replay_log(log, ["controller.entrance_pulses=16"])
    first = report.first_divergence
    assert first is not None and first.field in ("operation", "action_index", "outbox")


# --------------------------------------------------------------------------- cut logs


def test_a_truncated_log_replays_the_ticks_it_holds(log: Path, tmp_path: Path) -> None:
    full = replay_log(log)
    cut = tmp_path / "cut.mcap"
    data = log.read_bytes()
    cut.write_bytes(data[: len(data) * 3 // 5])
    report = replay_log(cut)
    assert report.truncated
    assert report.agreed, report.first_divergence
    assert 0 < report.ticks < full.ticks
    recovered = tmp_path / "recovered.mcap"
    recover(cut, recovered)
    again = replay_log(recovered)
    assert again.agreed, again.first_divergence
    assert report.ticks <= again.ticks <= report.ticks + 1  # the cut's last tick, kept whole


# --------------------------------------------------------------------------- bad input


def copy_without(log: Path, out: Path, dropped: str) -> None:
    """The log rewritten by the recorder with one topic left out."""
    metadata = read_metadata(log)[METADATA_NAME]
    topics: dict[int, str] = {}
    epoch = int(metadata["log_epoch_ns"])
    meta = {"config": metadata["config"], "seed": metadata["seed"]}
    with Recorder(out, meta, epoch_ns=epoch) as rec:
        for record in LogReader(log).records():
            if isinstance(record, RawMessage):
                topic = topics[record.channel_id]
                if topic != dropped and TOPICS[topic].message_encoding == "json":
                    rec.write(topic, record.log_time_ns - epoch, json.loads(record.data))
            elif isinstance(record, Channel):
                topics[record.id] = record.topic


def test_a_log_without_control_state_names_the_missing_topic(log: Path, tmp_path: Path) -> None:
    partial = tmp_path / "no_state.mcap"
    copy_without(log, partial, CONTROL_STATE)
    with pytest.raises(LogError, match="has no /control/state topic"):
        replay_log(partial)


def test_an_mcap_from_another_program_is_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:
        writer = Writer(f)
        writer.start()
        channel = writer.register_channel("/chatter", "json", 0)
        writer.add_message(channel, 0, b'{"text": "hi"}', 0)
        writer.finish()  # type: ignore[no-untyped-call]
    with pytest.raises(LogError, match="not a mazebot_lab log"):
        replay_log(other)


def test_bad_input_exits_2_with_one_error_line(log: Path, run_dir: Path) -> None:
    for args, needle in (
        ((str(run_dir / "summary.json"),), "is not an MCAP file"),
        ((str(run_dir / "missing.mcap"),), "does not exist"),
        ((str(log), "--set", "controller.bogus=1"), "bogus"),
    ):
        proc = python_m("mazebot_lab.replay", *args)
        assert proc.returncode == 2, proc.stderr
        assert_one_error_line(proc.stderr, needle)


# --------------------------------------------------------------------------- the main runner


@pytest.mark.slow
def test_backend_replay_through_the_runner_keeps_the_recorded_outcome(
    log: Path, run_dir: Path, tmp_path: Path
) -> None:
    out = tmp_path / "replayed"
    proc = python_m("mazebot_lab", "backend=replay", f"backend.log={log}", f"hydra.run.dir={out}")
    assert proc.returncode == 0, proc.stderr
    recorded = json.loads((run_dir / "summary.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == recorded["outcome"]
    assert summary["extra"]["replay"] == {
        "agreed": True,
        "ticks": recorded["frames"],
        "diverged_ticks": 0,
        "first_divergence": None,
    }
    assert (out / "trajectory.png").is_file()


@pytest.mark.slow
def test_backend_replay_without_a_log_is_bad_input(tmp_path: Path) -> None:
    proc = python_m("mazebot_lab", "backend=replay", f"hydra.run.dir={tmp_path / 'r'}")
    assert proc.returncode == 2
    assert_one_error_line(proc.stderr, "backend.log=RUN.mcap")
