"""The firmware in simavr: building ``firmware/simavr/harness.c`` and the firmware for a run's
config, and the harness's C interface through ctypes.

``build_firmware(cfg)`` writes the run config's ``tables.h`` into a cache directory (named by
a hash of its text) and runs ``make -C firmware simavr`` there, so another config never
touches the committed ``firmware/generated/tables.h``; make rebuilds only what changed. It
raises ``SimavrUnavailable`` (one line: which tool or package is missing) where avr-gcc,
the Arduino core or libsimavr-dev is absent.

``Harness`` is one emulated ATmega328P at 16 MHz running the firmware: ``run(until_cycle)``,
the motor pins, the encoder discs' speeds, the UART's byte queues, RAM reads and
probes, and three callbacks that the caller sets: a QTR read starts (the four td values),
the HMC5883L's data registers are read (the field), a probe address is reached.
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import BadInputError
from mazebot_lab.firmware.build import cache_dir
from mazebot_lab.firmware.header import render_header
from mazebot_lab.firmware.params import params_from_config

F_CPU_HZ = 16_000_000
HARNESS_VERSION = 3
FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "firmware"
LIBRARY_NAME = "libmazebot_simavr.so"
ELF_NAME = "mazebot.elf"
NO_SYMBOL = 0xFFFFFFFF
RUN_OK, RUN_CRASHED, RUN_DONE = 0, 1, 2

QtrCallback = Callable[[int, bool], tuple[float, float, float, float]]
MagCallback = Callable[[int], tuple[float, float, float]]
ProbeCallback = Callable[[int, int], None]

_QTR_FN = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_uint64, ctypes.c_int, ctypes.POINTER(ctypes.c_double)
)
_MAG_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_uint64, ctypes.POINTER(ctypes.c_double))
_PROBE_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_uint64, ctypes.c_int)


class SimavrUnavailable(BadInputError):
    """The simavr backend cannot run here: a tool or package it needs is missing."""


def _missing_tools() -> str | None:
    if not (FIRMWARE_DIR / "Makefile").is_file():
        return f"the firmware sources are not at {FIRMWARE_DIR} (backend=simavr needs a checkout)"
    for tool, package in (("avr-gcc", "gcc-avr avr-libc"), ("make", "make"), ("cc", "gcc")):
        if shutil.which(tool) is None:
            return f"{tool} is not on the PATH (apt-get install {package})"
    if not Path("/usr/share/arduino/hardware/arduino/avr/cores/arduino").is_dir():
        return "the Arduino core is missing (apt-get install arduino-core-avr)"
    if not Path("/usr/include/simavr/sim_avr.h").is_file():
        return (
            "libsimavr-dev is not installed (apt-get install simavr libsimavr-dev libsimavrparts1)"
        )
    return None


def unavailable_reason() -> str | None:
    """Why backend=simavr cannot run on this machine, or None when it can."""
    return _missing_tools()


def build_firmware(cfg: RunConfig) -> tuple[Path, Path]:
    """The harness library and the firmware .elf for ``cfg``'s tables, built if needed."""
    missing = _missing_tools()
    if missing is not None:
        raise SimavrUnavailable(f"backend=simavr: {missing}")
    header = render_header(params_from_config(cfg), cfg, ["(the run's composed config)"])
    digest = hashlib.sha256(header.encode()).hexdigest()[:16]
    where = cache_dir() / "simavr" / digest
    generated = where / "generated"
    build = where / "build"
    generated.mkdir(parents=True, exist_ok=True)
    with open(where / ".lock", "w") as lock:  # parallel sweep jobs build one at a time
        fcntl.flock(lock, fcntl.LOCK_EX)
        tables = generated / "tables.h"
        if not tables.is_file() or tables.read_text() != header:
            tables.write_text(header)
        done = subprocess.run(
            [
                "make",
                "-s",
                "-C",
                str(FIRMWARE_DIR),
                "simavr",
                f"BUILD={build}",
                f"GENERATED={generated}",
                f"PYTHON={sys.executable}",
            ],
            capture_output=True,
            text=True,
            check=False,
        )
    if done.returncode != 0:
        lines = [ln for ln in (done.stderr + done.stdout).splitlines() if ln.strip()]
        errors = [ln for ln in lines if "error" in ln.lower()] or lines[-1:]
        raise SimavrUnavailable(
            f"backend=simavr: the firmware build failed: {errors[0] if errors else 'make failed'}"
        )
    return build / LIBRARY_NAME, build / ELF_NAME


def _load(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    p, u8p = ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint8)
    sigs: dict[str, tuple[list[object], object]] = {
        "mbh_version": ([], ctypes.c_int),
        "mbh_open": ([ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t], p),
        "mbh_close": ([p], None),
        "mbh_error": ([p], ctypes.c_char_p),
        "mbh_set_callbacks": ([p, p, _QTR_FN, _MAG_FN, _PROBE_FN], None),
        "mbh_set_baud": ([p, ctypes.c_uint32], ctypes.c_int),
        "mbh_set_encoders": ([p, ctypes.c_double, ctypes.c_double, ctypes.c_double], None),
        "mbh_set_wheel_speeds": ([p, ctypes.c_double, ctypes.c_double], None),
        "mbh_wheel_travel": ([p, ctypes.c_int], ctypes.c_double),
        "mbh_motors": ([p, u8p], None),
        "mbh_uart_write": ([p, ctypes.c_char_p, ctypes.c_size_t], ctypes.c_size_t),
        "mbh_uart_read": ([p, ctypes.c_char_p, ctypes.c_size_t], ctypes.c_size_t),
        "mbh_uart_pending": ([p], ctypes.c_size_t),
        "mbh_symbol": ([p, ctypes.c_char_p], ctypes.c_uint32),
        "mbh_add_probe": ([p, ctypes.c_uint32], ctypes.c_int),
        "mbh_read_ram": ([p, ctypes.c_uint32, u8p, ctypes.c_size_t], ctypes.c_int),
        "mbh_cycle": ([p], ctypes.c_uint64),
        "mbh_run": ([p, ctypes.c_uint64], ctypes.c_int),
        "mbh_reset": ([p], None),
        "mbh_counters": ([p, ctypes.POINTER(ctypes.c_uint64)], None),
    }
    for name, (argtypes, restype) in sigs.items():
        fn = getattr(lib, name)
        fn.argtypes = argtypes
        fn.restype = restype
    return lib


class Harness:
    """One emulated ATmega328P running the firmware, stepped by ``run``."""

    def __init__(self, library: Path, elf: Path) -> None:
        self._lib = _load(library)
        if self._lib.mbh_version() != HARNESS_VERSION:
            raise SimavrUnavailable(
                f"backend=simavr: {library} is harness version {self._lib.mbh_version()}, "
                f"this mazebot_lab needs {HARNESS_VERSION} (rebuild: make -C firmware simavr)"
            )
        error = ctypes.create_string_buffer(256)
        handle = self._lib.mbh_open(str(elf).encode(), error, len(error))
        if not handle:
            raise SimavrUnavailable(f"backend=simavr: {error.value.decode(errors='replace')}")
        self._h = ctypes.c_void_p(handle)
        self._rx = ctypes.create_string_buffer(4096)
        self._motors = (ctypes.c_uint8 * 4)()
        self._qtr: QtrCallback | None = None
        self._mag: MagCallback | None = None
        self._probe: ProbeCallback | None = None
        self._error: BaseException | None = None
        # Kept alive as long as the harness may call them.
        self._c_qtr = _QTR_FN(self._on_qtr)
        self._c_mag = _MAG_FN(self._on_mag)
        self._c_probe = _PROBE_FN(self._on_probe)
        self._lib.mbh_set_callbacks(self._h, None, self._c_qtr, self._c_mag, self._c_probe)

    # -- callbacks (an exception inside one is kept and raised by run)

    def on_qtr(self, fn: QtrCallback) -> None:
        self._qtr = fn

    def on_mag(self, fn: MagCallback) -> None:
        self._mag = fn

    def on_probe(self, fn: ProbeCallback) -> None:
        self._probe = fn

    def _on_qtr(
        self, _ctx: object, cycle: int, emitters: int, td: ctypes.Array[ctypes.c_double]
    ) -> None:
        if self._qtr is None or self._error is not None:
            return
        try:
            values = self._qtr(cycle, bool(emitters))
        except BaseException as exc:  # carried across the C frames to run()
            self._error = exc
            return
        for i in range(4):
            td[i] = values[i]

    def _on_mag(self, _ctx: object, cycle: int, flux: ctypes.Array[ctypes.c_double]) -> None:
        if self._mag is None or self._error is not None:
            return
        try:
            values = self._mag(cycle)
        except BaseException as exc:
            self._error = exc
            return
        for i in range(3):
            flux[i] = values[i]

    def _on_probe(self, _ctx: object, cycle: int, probe: int) -> None:
        if self._probe is None or self._error is not None:
            return
        try:
            self._probe(cycle, probe)
        except BaseException as exc:
            self._error = exc

    # -- the chip

    @property
    def cycle(self) -> int:
        return int(self._lib.mbh_cycle(self._h))

    def run(self, until_cycle: int) -> None:
        """Run the firmware until the cycle counter reaches ``until_cycle``."""
        state = self._lib.mbh_run(self._h, until_cycle)
        if self._error is not None:
            error, self._error = self._error, None
            raise error
        if state != RUN_OK:
            raise RuntimeError(self._lib.mbh_error(self._h).decode(errors="replace"))

    def reset(self) -> None:
        """The chip's reset: the firmware starts over; the world outside it stays."""
        self._lib.mbh_reset(self._h)

    def motors(self) -> tuple[int, int, int, int]:
        """duty_left, duty_right, dir_left, dir_right as the pins drive them."""
        self._lib.mbh_motors(self._h, self._motors)
        m = self._motors
        return (m[0], m[1], m[2], m[3])

    def set_encoders(
        self, segments_per_m: float, travel_left_m: float, travel_right_m: float
    ) -> None:
        self._lib.mbh_set_encoders(self._h, segments_per_m, travel_left_m, travel_right_m)

    def set_wheel_speeds(self, left_mps: float, right_mps: float) -> None:
        self._lib.mbh_set_wheel_speeds(self._h, left_mps, right_mps)

    def wheel_travel_m(self) -> tuple[float, float]:
        return (self._lib.mbh_wheel_travel(self._h, 0), self._lib.mbh_wheel_travel(self._h, 1))

    def set_baud(self, baud: int) -> None:
        if self._lib.mbh_set_baud(self._h, baud) != 0:
            raise BadInputError(self._lib.mbh_error(self._h).decode())

    def uart_write(self, data: bytes) -> int:
        """Queue bytes for the firmware's UART (they enter at the link's rate)."""
        return int(self._lib.mbh_uart_write(self._h, data, len(data)))

    def uart_read(self) -> bytes:
        """The bytes the firmware sent since the last call."""
        out = bytearray()
        while True:
            n = self._lib.mbh_uart_read(self._h, self._rx, len(self._rx))
            out += self._rx.raw[:n]
            if n < len(self._rx):
                return bytes(out)

    def uart_pending(self) -> int:
        return int(self._lib.mbh_uart_pending(self._h))

    def symbol(self, name: str) -> int:
        address = int(self._lib.mbh_symbol(self._h, name.encode()))
        if address == NO_SYMBOL:
            raise RuntimeError(f"the firmware has no single symbol {name!r}")
        return address

    def add_probe(self, pc: int) -> int:
        index = int(self._lib.mbh_add_probe(self._h, pc))
        if index < 0:
            raise RuntimeError(self._lib.mbh_error(self._h).decode())
        return index

    def read_ram(self, address: int, size: int) -> bytes:
        buf = (ctypes.c_uint8 * size)()
        if self._lib.mbh_read_ram(self._h, address, buf, size) != 0:
            raise RuntimeError(self._lib.mbh_error(self._h).decode())
        return bytes(buf)

    def counters(self) -> dict[str, int]:
        out = (ctypes.c_uint64 * 3)()
        self._lib.mbh_counters(self._h, out)
        return {"qtr_reads": out[0], "mag_samples": out[1], "uart_dropped": out[2]}

    def close(self) -> None:
        if self._h:
            self._lib.mbh_close(self._h)
            self._h = ctypes.c_void_p()

    def __del__(self) -> None:
        if getattr(self, "_h", None):
            self.close()
