"""The robot's serial port, non-blocking: pyserial's ``serial_for_url`` under a small protocol.

``backend.port`` is a device path (``/dev/rfcomm0``, ``/dev/cu.HC-05-DevB``, ``COM5``) or a
pyserial URL (``socket://HOST:PORT``, ``loop://``). Reads return whatever has arrived (maybe
nothing) and never wait; a port that went away (the Bluetooth link dropped, the socket
closed, the USB adapter pulled) raises ``PortClosed`` from ``read`` or ``write``.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from typing import Protocol

import serial  # type: ignore[import-untyped]

from mazebot_lab.errors import BadInputError

READ_CHUNK = 4096  # bytes taken per read: 4 s of the HC-05's 9600 baud
WRITE_TIMEOUT_S = 1.0  # a write that cannot go out in this long: the port is gone


class PortClosed(Exception):
    """The port cannot be read or written any more (the message says why)."""


class SerialLinkError(BadInputError):
    """The robot's port cannot be opened, or the robot on it is not the one configured."""


class Port(Protocol):
    """A byte stream to the robot that never blocks on reading."""

    name: str

    def read(self) -> bytes:
        """What has arrived since the last read (b"" if nothing); PortClosed when gone."""
        ...

    def write(self, data: bytes) -> None:
        """Send ``data``; PortClosed when the port is gone."""
        ...

    def close(self) -> None: ...


class PySerialPort:
    """A pyserial port (device or URL) opened for non-blocking reads."""

    def __init__(self, handle: serial.SerialBase, name: str) -> None:
        self._handle = handle
        self.name = name
        self.closed = False

    def read(self) -> bytes:
        if self.closed:
            raise PortClosed(f"{self.name} is closed")
        try:
            data = self._handle.read(READ_CHUNK)
        except (serial.SerialException, OSError) as exc:
            raise PortClosed(f"{self.name}: {exc}") from None
        return bytes(data)

    def write(self, data: bytes) -> None:
        if self.closed:
            raise PortClosed(f"{self.name} is closed")
        if not data:
            return
        try:
            self._handle.write(data)
        except serial.SerialTimeoutException:
            raise PortClosed(
                f"{self.name}: {len(data)} bytes could not be sent in {WRITE_TIMEOUT_S} s"
            ) from None
        except (serial.SerialException, OSError) as exc:
            raise PortClosed(f"{self.name}: {exc}") from None

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        with contextlib.suppress(serial.SerialException, OSError):  # already gone: closed
            self._handle.close()


def _open(url: str, baudrate: int) -> serial.SerialBase:
    return serial.serial_for_url(url, baudrate=baudrate, timeout=0, write_timeout=WRITE_TIMEOUT_S)


def _attempt(
    opener: Callable[[str, int], serial.SerialBase],
    url: str,
    baudrate: int,
    outcome: list[serial.SerialBase | BaseException],
) -> None:
    try:
        outcome.append(opener(url, baudrate))
    except BaseException as exc:  # handed to the caller's thread
        outcome.append(exc)


def open_port(
    url: str,
    baudrate: int,
    attempts: int,
    retry_delay_s: float,
    timeout_s: float = 10.0,
    sleep: Callable[[float], None] = time.sleep,
    opener: Callable[[str, int], serial.SerialBase] = _open,
) -> PySerialPort:
    """Open ``url`` (a device path or a pyserial URL), ``attempts`` times at most.

    An attempt that has not returned after ``timeout_s`` (an RFCOMM device opens the
    Bluetooth connection in ``open``, which can take long when the robot is off or out of
    range) ends the trying: it cannot be abandoned and tried again meanwhile.
    SerialLinkError, naming the port and the last reason, when no attempt succeeded.
    """
    if attempts < 1:
        raise SerialLinkError(f"backend.connect_attempts={attempts} must be at least 1")
    last = ""
    for attempt in range(attempts):
        if attempt:
            sleep(retry_delay_s)
        outcome: list[serial.SerialBase | BaseException] = []
        worker = threading.Thread(
            target=_attempt, args=(opener, url, baudrate, outcome), name=f"open {url}", daemon=True
        )
        worker.start()
        worker.join(timeout_s)
        if not outcome:
            raise SerialLinkError(
                f"backend.port={url!r} did not open within {timeout_s:g} s "
                "(backend.connect_timeout_s): is the robot switched on and in range?"
            )
        result = outcome[0]
        if isinstance(result, ValueError):  # not a URL pyserial knows, a bad baud rate
            raise SerialLinkError(f"backend.port={url!r}: {result}") from None
        if isinstance(result, serial.SerialException | OSError):
            last = str(result)
            continue
        if isinstance(result, BaseException):
            raise result
        return PySerialPort(result, url)
    raise SerialLinkError(
        f"backend.port={url!r} could not be opened ({attempts} attempts, "
        f"{retry_delay_s} s apart): {last}"
    )
