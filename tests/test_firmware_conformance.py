"""controller.implementation=firmware in the simulator, and its log replayed through both
controllers (the whole set: python -m mazebot_lab.firmware conformance)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from firmware_vectors import needs_compiler

from mazebot_lab.firmware.conformance import record
from mazebot_lab.firmware.controller import build_id
from mazebot_lab.firmware.select import META_FIRMWARE_BUILD
from mazebot_lab.logs.loader import require_mazebot_log
from mazebot_lab.replay import main as replay_main


@pytest.fixture(scope="module")
def firmware_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    needs_compiler()
    log = record(
        "lab1", ("maze=lab1", "controller.implementation=firmware"), tmp_path_factory.mktemp("fw")
    )
    return log.parent


def test_the_firmware_core_drives_lab1_to_its_target(firmware_run: Path) -> None:
    summary = json.loads((firmware_run / "summary.json").read_text())
    assert summary["outcome"] == "reached_target"
    assert summary["frames"] > 100


def test_the_log_records_the_core_librarys_build_hash(firmware_run: Path) -> None:
    metadata = require_mazebot_log(firmware_run / "run.mcap")
    assert metadata[META_FIRMWARE_BUILD] == build_id()
    assert "implementation: firmware" in metadata["config"]


@pytest.mark.parametrize("implementation", ["python", "firmware"])
def test_both_controllers_make_every_recorded_decision_of_the_firmware_run(
    firmware_run: Path, implementation: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code = replay_main([str(firmware_run / "run.mcap"), "--controller", implementation])
    out = capsys.readouterr().out
    assert code == 0, out
    assert f"through the {implementation} controller" in out
    assert "agreed" in out


def test_an_unknown_replay_controller_is_refused(
    firmware_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exited:
        replay_main([str(firmware_run / "run.mcap"), "--controller", "rust"])
    assert exited.value.code == 2
    assert "invalid choice: 'rust'" in capsys.readouterr().err
