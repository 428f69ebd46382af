"""report/png.py: the PNG it writes reads back as the same pixels, dpi and text."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from mazebot_lab.report.png import png_bytes

_PICTURES = st.tuples(st.integers(1, 40), st.integers(1, 40)).flatmap(
    lambda shape: arrays(np.uint8, (*shape, 4))
)


@given(_PICTURES, st.floats(10, 600), st.sampled_from([0, 1, 6, 9]))
def test_a_png_reads_back_as_its_pixels(rgba: np.ndarray, dpi: float, level: int) -> None:
    with Image.open(io.BytesIO(png_bytes(rgba, dpi, "mazebot_lab test", level))) as image:
        image.load()  # every chunk's CRC and the picture's zlib stream checked
        assert (image.format, image.mode, image.size) == ("PNG", "RGBA", rgba.shape[1::-1])
        assert np.array_equal(np.asarray(image), rgba)
        assert image.info["Software"] == "mazebot_lab test"
        assert image.info["dpi"] == pytest.approx((dpi, dpi), abs=0.03)


def test_a_picture_that_is_not_rgba_bytes_is_refused() -> None:
    with pytest.raises(ValueError, match=r"height x width x 4 bytes, not \(2, 3, 3\)"):
        png_bytes(np.zeros((2, 3, 3), np.uint8), 100, "")
    with pytest.raises(ValueError, match="height x width x 4 bytes"):
        png_bytes(np.zeros((2, 3, 4), np.float32), 100, "")  # type: ignore[arg-type]
