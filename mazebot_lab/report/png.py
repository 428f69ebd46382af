"""A PNG of an RGBA picture with one row filter for every row (trajectory.png).

matplotlib writes PNGs through Pillow, which filters every row with each of PNG's five row
filters and keeps the one that looks best (libpng's heuristic) and has no setting to do
otherwise: on a 16x16 maze's trajectory.png (1331 x 1056 pixels) that is most of its
41 ms. The Up filter alone (each byte less the one above it), which suits these pictures
of flat colour and lines, writes the same pixels in a third of the time (numpy, then zlib at
level 1), the file 140 KB instead of 123. The chunks are imsave's: the picture, its dpi
(pHYs) and matplotlib's Software text.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import numpy.typing as npt

SIGNATURE = b"\x89PNG\r\n\x1a\n"
UP = 2  # PNG's row filter 2: each byte less the byte above it (the first row as it is)
RGBA = 6  # IHDR colour type: truecolour with alpha, 8 bits a sample
INCH_M = 0.0254


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(rgba: npt.NDArray[np.uint8], dpi: float, software: str, level: int = 1) -> bytes:
    """The PNG of ``rgba`` (height x width x 4 bytes, the top row first)."""
    if rgba.ndim != 3 or rgba.shape[2] != 4 or rgba.dtype != np.uint8:
        raise ValueError(f"a PNG is written of height x width x 4 bytes, not {rgba.shape}")
    height, width, _ = rgba.shape
    rows = np.ascontiguousarray(rgba).reshape(height, width * 4)
    filtered = np.empty((height, width * 4 + 1), np.uint8)
    filtered[:, 0] = UP
    filtered[0, 1:] = rows[0]  # the row above the first is zeros
    np.subtract(rows[1:], rows[:-1], out=filtered[1:, 1:])  # modulo 256
    per_m = int(dpi / INCH_M + 0.5)  # as Pillow writes the dpi
    return b"".join(
        (
            SIGNATURE,
            _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, RGBA, 0, 0, 0)),
            _chunk(b"pHYs", struct.pack(">IIB", per_m, per_m, 1)),  # 1: per metre
            _chunk(b"tEXt", b"Software\0" + software.encode("latin-1")),
            _chunk(b"IDAT", zlib.compress(filtered.tobytes(), level)),
            _chunk(b"IEND", b""),
        )
    )


def write_png(
    path: Path, rgba: npt.NDArray[np.uint8], dpi: float, software: str, level: int = 1
) -> None:
    path.write_bytes(png_bytes(rgba, dpi, software, level))
