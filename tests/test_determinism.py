"""The same config and seed give the same log; another seed gives another.

Nothing in a log's messages depends on the wall clock: log and publish times are sim time,
sequence numbers count messages. Only where chunks end does (the recorder flushes once a
wall second), so the logs are compared record by record, not byte by byte.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from mcap.records import Channel, Header, Metadata, Schema

from mazebot_lab.logs.loader import LogReader, RawMessage, load_log
from mazebot_lab.logs.topics import CONTROL_STATE, REFLECTANCE

ROOT = Path(__file__).resolve().parents[1]
RUN = ("maze=lab3", "backend.max_sim_time_s=30")
WALL_CLOCK_SUMMARY_FIELDS = ("wall_time_s",)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Three runs side by side: seed 3 twice, seed 4 once."""
    base = tmp_path_factory.mktemp("determinism")
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "MAZEBOT_DEBUG")}
    dirs = {"a": base / "a", "b": base / "b", "other_seed": base / "c"}
    seeds = {"a": 3, "b": 3, "other_seed": 4}
    procs = {
        name: subprocess.Popen(
            [
                sys.executable,
                "-m",
                "mazebot_lab",
                *RUN,
                f"seed={seeds[name]}",
                f"hydra.run.dir={d}",
            ],
            cwd=ROOT,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, d in dirs.items()
    }
    for proc in procs.values():
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
    return dirs


def records(log: Path) -> list[tuple[object, ...]]:
    """Every record of the log that carries data, in file order, with its message topic."""
    topics: dict[int, str] = {}
    out: list[tuple[object, ...]] = []
    for r in LogReader(log).records():
        if isinstance(r, RawMessage):
            out.append((topics[r.channel_id], r.sequence, r.log_time_ns, r.publish_time_ns, r.data))
        elif isinstance(r, Channel):
            topics[r.id] = r.topic
            out.append(("channel", r.topic, r.message_encoding, r.metadata))
        elif isinstance(r, Schema):
            out.append(("schema", r.name, r.encoding, r.data))
        elif isinstance(r, Metadata):
            out.append(("metadata", r.name, tuple(sorted(r.metadata.items()))))
        elif isinstance(r, Header):
            out.append(("header", r.profile, r.library))
    return out


def test_the_same_seed_gives_the_same_messages_on_every_topic(runs: dict[str, Path]) -> None:
    a, b = records(runs["a"] / "run.mcap"), records(runs["b"] / "run.mcap")
    assert len(a) > 1000
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        assert x == y, f"record {i} differs: {x!r} != {y!r}"


def test_the_same_seed_gives_the_same_tables_and_summary(runs: dict[str, Path]) -> None:
    a, b = load_log(runs["a"] / "run.mcap"), load_log(runs["b"] / "run.mcap")
    assert a.keys() == b.keys()
    for topic in a:
        pd.testing.assert_frame_equal(a[topic], b[topic], obj=topic)
    sa, sb = (json.loads((runs[k] / "summary.json").read_text()) for k in ("a", "b"))
    for field in WALL_CLOCK_SUMMARY_FIELDS:
        sa.pop(field), sb.pop(field)
    assert sa == sb


def test_another_seed_gives_another_log(runs: dict[str, Path]) -> None:
    a = load_log(runs["a"] / "run.mcap", [REFLECTANCE, CONTROL_STATE])
    c = load_log(runs["other_seed"] / "run.mcap", [REFLECTANCE, CONTROL_STATE])
    # Sensor gains and read noise are drawn from the seeded generator.
    assert not a[REFLECTANCE].equals(c[REFLECTANCE])
    assert records(runs["a"] / "run.mcap") != records(runs["other_seed"] / "run.mcap")


def test_a_run_leaves_the_garbage_collector_as_it_found_it() -> None:
    """``heap_frozen`` keeps the objects alive at its start out of the collector's passes
    while a run drives, and hands them back when it ends, even when the run fails."""
    import gc

    from mazebot_lab.runner import heap_frozen

    assert gc.get_freeze_count() == 0
    with heap_frozen():
        assert gc.get_freeze_count() > 0
    assert gc.get_freeze_count() == 0
    with pytest.raises(RuntimeError), heap_frozen():
        raise RuntimeError("the run failed")
    assert gc.get_freeze_count() == 0
