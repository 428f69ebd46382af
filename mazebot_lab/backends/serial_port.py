"""The robot's serial port, non-blocking: pyserial's ``serial_for_url`` under a small protocol.

``backend.port`` is a device path (``/dev/rfcomm0``, ``/dev/cu.HC-05-DevB``, ``COM5``) or a
pyserial URL (``socket://HOST:PORT``, ``loop://``). Reads return whatever has arrived (maybe
nothing) and never wait; a port that went away (the Bluetooth link dropped, the socket
closed, the USB adapter pulled) raises ``PortClosed`` from ``read`` or ``write``.
"""

from __future__ import annotations

import contextlib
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


def open_port(
    url: str,
    baudrate: int,
    attempts: int,
    retry_delay_s: float,
    sleep: Callable[[float], None] = time.sleep,
) -> PySerialPort:
    """Open ``url`` (a device path or a pyserial URL), ``attempts`` times at most.

    SerialLinkError, naming the port and the last reason, when every attempt failed.
    """
    if attempts < 1:
        raise SerialLinkError(f"backend.connect_attempts={attempts} must be at least 1")
    last = ""
    for attempt in range(attempts):
        if attempt:
            sleep(retry_delay_s)
        try:
            handle = serial.serial_for_url(
                url, baudrate=baudrate, timeout=0, write_timeout=WRITE_TIMEOUT_S
            )
        except ValueError as exc:  # not a URL pyserial knows, a bad baud rate
            raise SerialLinkError(f"backend.port={url!r}: {exc}") from None
        except (serial.SerialException, OSError) as exc:
            last = str(exc)
            continue
        return PySerialPort(handle, url)
    raise SerialLinkError(
        f"backend.port={url!r} could not be opened ({attempts} attempts, "
        f"{retry_delay_s} s apart): {last}"
    )
