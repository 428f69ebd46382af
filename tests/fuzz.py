"""Shared pieces of the fuzz suite (tests/test_fuzz_*.py): byte mutations, and the settings
that keep it short. Every test states its number of cases in ``settings(max_examples=...)``;
the README's Reliability section gives their sum."""

from __future__ import annotations

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

# A case that takes longer than this is a failure: no input may hang the code under test.
DEADLINE_MS = 10_000  # generous: this machine's load varies


def fuzz(cases: int) -> settings:
    return settings(
        max_examples=cases,
        deadline=DEADLINE_MS,
        derandomize=True,  # the same cases each run: a failure here fails again
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


@st.composite
def mutated(draw: st.DrawFn, original: bytes) -> bytes:
    """``original`` with a few random edits: bytes flipped, cut, inserted or the tail lost."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "delete", "insert", "truncate", "duplicate"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif kind == "delete" and data:
            del data[at : at + draw(st.integers(1, 64))]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=32))
        elif kind == "truncate":
            del data[at:]
        elif kind == "duplicate" and data:
            data[at:at] = data[at : at + draw(st.integers(1, 256))]
    return bytes(data)
