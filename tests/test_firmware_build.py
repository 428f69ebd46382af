"""The firmware's generated header and its AVR build (make -C firmware)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from subprocesses import ROOT

from mazebot_lab.firmware.__main__ import header_text
from mazebot_lab.firmware.__main__ import main as firmware_main

HEADER = ROOT / "firmware" / "generated" / "tables.h"
ARDUINO_CORE = Path("/usr/share/arduino/hardware/arduino/avr/cores/arduino")


def test_the_committed_header_is_the_default_configs() -> None:
    assert HEADER.read_text() == header_text([]), (
        "firmware/generated/tables.h is stale: run python -m mazebot_lab.firmware header"
    )


def test_the_header_carries_the_tables_and_follows_an_override() -> None:
    default = header_text([])
    assert ".turn_pulses = {{0, 0}, {6, 6}, {6, 6}, {13, 13}, {0, 0}}" in default  # Table 2
    assert ".linear_duty = {{90, 90}, {50, 120}, {120, 50}}" in default  # Table 5
    assert ".y_below_uT = -300" in default
    changed = header_text(["controller.front_stop_us=70", "localization=y_and_z"])
    assert ".front_stop_us = 70" in changed and ".strategy = 1" in changed
    assert "controller.front_stop_us=70 localization=y_and_z" in changed


def test_check_reports_a_stale_header_and_a_bad_override(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stale = tmp_path / "tables.h"
    stale.write_text("/* old */\n")
    assert firmware_main(["header", "--check", "-o", str(stale)]) == 1
    assert stale.read_text() == "/* old */\n"
    assert firmware_main(["header", "-o", str(stale)]) == 0
    assert firmware_main(["header", "--check", "-o", str(stale)]) == 0
    capsys.readouterr()
    assert firmware_main(["header", "-o", str(stale), "controller.front_stop_us=x"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1
    assert "front_stop_us" in err


@pytest.mark.skipif(
    shutil.which("avr-gcc") is None or not ARDUINO_CORE.is_dir(),
    reason="needs gcc-avr, avr-libc and arduino-core-avr (apt install gcc-avr avr-libc "
    "arduino-core-avr)",
)
def test_make_builds_the_elf_and_hex_within_the_flash_and_ram_gates(tmp_path: Path) -> None:
    build = tmp_path / "build"
    done = subprocess.run(
        ["make", "-C", str(ROOT / "firmware"), f"BUILD={build}", f"PYTHON={sys.executable}"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    sizes = re.search(r"flash (\d+) of 32256 bytes, static RAM (\d+) of 1536 bytes", done.stdout)
    assert sizes is not None, done.stdout[-500:]
    assert int(sizes[1]) <= 32256 and int(sizes[2]) <= 1536
    assert (build / "mazebot.elf").stat().st_size > 0
    hex_lines = (build / "mazebot.hex").read_text().splitlines()
    assert hex_lines[-1] == ":00000001FF"  # Intel HEX end-of-file record
    assert HEADER.read_text() == header_text([])  # the build step left the header as it was


SIMAVR = Path("/usr/include/simavr/sim_avr.h")


@pytest.mark.skipif(
    shutil.which("avr-gcc") is None or not SIMAVR.exists(),
    reason="needs gcc-avr, avr-libc, simavr and libsimavr-dev (apt install gcc-avr avr-libc "
    "simavr libsimavr-dev)",
)
def test_the_core_on_the_emulated_avr_makes_the_golden_decisions(tmp_path: Path) -> None:
    # Every scenario's first ticks, and a copy with one expected duty changed.
    scenarios = json.loads((ROOT / "tests/data/golden/control_steps.json").read_text())
    short = [dict(s, ticks=s["ticks"][:150]) for s in scenarios[:2]]
    tampered = json.loads(json.dumps(short[:1]))
    tampered[0]["name"] = "tampered"
    tampered[0]["ticks"][40]["out"][0] += 1
    golden = tmp_path / "golden.json"
    golden.write_text(json.dumps(short + tampered))
    out = tmp_path / "cycles.json"
    script = ROOT / "firmware" / "simavr" / "run_vectors.py"
    done = subprocess.run(
        [sys.executable, str(script), str(golden), "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    results = {r["scenario"]: r for r in json.loads(out.read_text())}
    assert done.returncode == 1, done.stdout + done.stderr  # the tampered copy fails
    for s in short:
        assert results[s["name"]]["ticks"] == 150
        assert results[s["name"]]["mismatches"] == 0
        assert 0 < results[s["name"]]["max_cycles"] < 16_000_000 * 0.05  # within the period
    assert results["tampered"]["mismatches"] == 1
    assert results["tampered"]["first_mismatch"] == 40


@pytest.mark.parametrize(
    "controller", sorted(p.stem for p in (ROOT / "conf" / "controller").glob("*.yaml"))
)
def test_every_shipped_controller_makes_a_header(controller: str) -> None:
    text = header_text([f"controller={controller}"])
    assert f"controller={controller}" in text and "#define MB_PARAMS_INIT {" in text
