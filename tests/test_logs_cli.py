"""``python -m mazebot_lab.logs info|recover``: exit 0 with a report, 2 with one error line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.writer import Writer

from mazebot_lab.logs.__main__ import main
from mazebot_lab.logs.layout import shipped_layout_text
from mazebot_lab.logs.recorder import Recorder, epoch_ns
from mazebot_lab.logs.topics import ENCODERS, EVENTS
from mazebot_lab.maze.model import Maze

CONFIG = "maze:\n  name: lab3\nlighting:\n  name: office\n"


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "run.mcap"
    with Recorder(path, {"config": CONFIG, "seed": "12"}) as rec:
        rec.write_maze(Maze.empty(2, 2), 0)
        for i in range(2000):
            rec.write(ENCODERS, 1_000_000_000 + i * 50_000_000,
                      {"left": i, "right": i, "left_total": i, "right_total": i})  # fmt: skip
        rec.write_event(1_000_000_000, "target_reached", "cell (1, 1)")
    return path


def test_info_lists_topics_counts_times_and_config(
    run_log: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["info", str(run_log)]) == 0
    out = capsys.readouterr().out
    assert "mazebot_lab log, version 0.1.0" in out and "seed 12" in out
    assert "start 0.000 s, end 100.950 s, duration 100.950 s, 2004 messages" in out
    lines = {line.split()[0]: line.split()[1:] for line in out.splitlines() if "/" in line[:4]}
    assert lines[ENCODERS] == ["2000", "mazebot_lab.Encoders"]
    assert lines[EVENTS] == ["1", "mazebot_lab.Event"]
    assert lines["/scene/maze"] == ["1", "foxglove.SceneUpdate"]
    assert "  config: maze lab3, lighting office (--config for all of it)" in out
    assert "name: lab3" not in out
    assert "truncated" not in out
    assert main(["info", "--config", str(run_log)]) == 0
    assert "  config:\n    maze:\n      name: lab3\n" in capsys.readouterr().out


def test_info_gives_sim_time_and_the_epoch(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "run.mcap"
    with Recorder(path, {"config": CONFIG}, epoch_ns=epoch_ns("2026-01-01T00:00:00Z")) as rec:
        rec.write_event(2_000_000_000, "collision", "post")
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "start 2.000 s, end 2.000 s" in out
    assert "the epoch 2026-01-01T00:00:00Z" in out


def test_recover_prints_one_line(
    run_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(run_log.read_bytes()[:20_000])
    assert main(["info", str(cut)]) == 0
    assert "truncated: read up to its last whole chunk" in capsys.readouterr().out
    assert main(["recover", str(cut), str(tmp_path / "ok.mcap")]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    assert out.startswith("recovered ") and "from truncated" in out


def test_info_says_when_a_log_is_not_from_mazebot_lab(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "other.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_message(w.register_channel("/x", "json", 0), 5, b"{}", 5)
        w.finish()  # type: ignore[no-untyped-call]
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "not a mazebot_lab log" in out and "/x" in out


@pytest.mark.parametrize(
    ("args", "content", "message"),
    [
        (["info", "{d}/nope.mcap"], None, "'{d}/nope.mcap' does not exist"),
        (["info", "{d}/notes.mcap"], b"hello\n", "'{d}/notes.mcap' is not an MCAP file"),
        (["info", "{d}/empty.mcap"], b"", "'{d}/empty.mcap' is empty"),
        (["recover", "{d}/a.mcap", "{d}/b.mcap"], b"hello\n", "'{d}/a.mcap' is not an MCAP"),
        (["recover", "{d}/a.mcap", "{d}/no/b.mcap"], b"\x89MCAP0\r\n", "'{d}/no' does not"),
    ],
)
def test_bad_input_exits_2_with_one_error_line(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    content: bytes | None,
    message: str,
) -> None:
    argv = [a.format(d=tmp_path) for a in args]
    if content is not None:
        Path(argv[1]).write_bytes(content)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
    assert message.format(d=tmp_path) in err


def test_the_module_runs_and_hides_tracebacks(tmp_path: Path) -> None:
    bad = tmp_path / "random.mcap"
    bad.write_bytes(bytes(range(256)) * 4)
    done = subprocess.run(
        [sys.executable, "-m", "mazebot_lab.logs", "info", str(bad)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.startswith("error: ") and "Traceback" not in done.stderr
    usage = subprocess.run(
        [sys.executable, "-m", "mazebot_lab.logs", "frobnicate"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert usage.returncode == 2 and "Traceback" not in usage.stderr


def test_layout_shows_the_scene_sensors_thresholds_operation_and_events(tmp_path: Path) -> None:
    out = tmp_path / "layout.json"
    assert main(["layout", str(out)]) == 0
    written = json.loads(out.read_text())
    assert out.read_text() == shipped_layout_text()  # the shipped file is this command's
    panels = written["configById"]
    scene = panels["3D!scene"]["topics"]
    assert all(scene[t]["visible"] for t in ("/scene/maze", "/scene/robot", "/scene/trail"))
    sides = [p["value"] for p in panels["Plot!sides"]["paths"]]
    assert sides[:2] == ["/sensors/reflectance.side_left_us", "/sensors/reflectance.side_right_us"]
    assert sides[2:] == ["38", "80", "150", "39", "80", "140"]  # Table 4's bin edges
    assert "60" in [p["value"] for p in panels["Plot!front"]["paths"]]
    assert "-300" in [p["value"] for p in panels["Plot!magnetometer"]["paths"]]
    transitions = panels["StateTransitions!operation"]["paths"]
    assert transitions[0]["value"] == "/control/state.operation"
    assert panels["RosOut!events"]["topicToRender"] == "/events/log"
    image = panels["Image!camera"]["imageMode"]
    assert (image["imageTopic"], image["calibrationTopic"]) == (
        "/camera/image",
        "/camera/calibration",
    )

    def leaves(node: object) -> list[str]:
        if isinstance(node, str):
            return [node]
        assert isinstance(node, dict)
        return leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(written["layout"])) == sorted(panels)


def test_layout_takes_a_logs_own_thresholds(tmp_path: Path) -> None:
    controller = "controller:\n  front_stop_us: 75\n  border: {y_threshold_uT: -250}\n"
    controller += "  linear:\n    td_left_bins_us: [[0, 30], [31, 2000]]\n"
    controller += "    td_right_bins_us: [[0, 40], [41, 2000]]\n"
    log = tmp_path / "run.mcap"
    with Recorder(log, {"config": controller}) as rec:
        rec.write_event(0, "start")
    out = tmp_path / "layout.json"
    assert main(["layout", str(out), "--log", str(log)]) == 0
    panels = json.loads(out.read_text())["configById"]
    assert [p["value"] for p in panels["Plot!sides"]["paths"]][2:] == ["30", "40"]
    assert "75" in [p["value"] for p in panels["Plot!front"]["paths"]]
    assert "-250" in [p["value"] for p in panels["Plot!magnetometer"]["paths"]]
