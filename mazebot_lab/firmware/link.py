"""The control core's link codec (``firmware/core/mb_codec.c``) behind the Python codec's
interface, so the two can be held to the same frames (golden vectors, fuzzing)."""

from __future__ import annotations

import ctypes
from collections import Counter

from mazebot_lab.firmware.controller import core_library, from_message, to_message
from mazebot_lab.firmware.structs import MAX_FRAME_BYTES, MbDecoder, MbMessage
from mazebot_lab.link.codec import BAD_CHECKSUM, MALFORMED, NO_CHECKSUM, OVERSIZE, TRUNCATED
from mazebot_lab.link.messages import Message

DROP_REASONS = (OVERSIZE, TRUNCATED, NO_CHECKSUM, BAD_CHECKSUM, MALFORMED)  # enum mb_drop


class CoreDecoder:
    """``link.codec.Decoder`` on the C decoder: feed bytes, get the whole messages."""

    def __init__(self) -> None:
        self._lib = core_library()
        self._decoder = MbDecoder()
        self._message = MbMessage()
        self._lib.decoder_init(ctypes.byref(self._decoder))

    def feed(self, data: bytes) -> list[Message]:
        messages: list[Message] = []
        feed, decoder, message = self._lib.decoder_feed, self._decoder, self._message
        for byte in data:
            if feed(ctypes.byref(decoder), byte, ctypes.byref(message)):
                messages.append(from_message(message))
        return messages

    @property
    def dropped(self) -> Counter[str]:
        """Dropped frames by reason (the Python decoder's names)."""
        counts = self._decoder.dropped
        return Counter({r: counts[i] for i, r in enumerate(DROP_REASONS) if counts[i]})

    @property
    def skipped_bytes(self) -> int:
        return int(self._decoder.skipped_bytes)

    @property
    def buffered(self) -> int:
        """Bytes held of the frame in progress (at most MAX_FRAME_BYTES - 1)."""
        return int(self._decoder.length)


def core_encode(message: Message) -> bytes:
    """The C encoder's frame for ``message``; ValueError when it refuses it."""
    c_message, _keep = to_message(message)
    out = (ctypes.c_uint8 * MAX_FRAME_BYTES)()
    n = core_library().encode(ctypes.byref(c_message), out, MAX_FRAME_BYTES)
    if n == 0:
        raise ValueError(f"the core's encoder refuses {message!r}")
    return bytes(out[:n])
