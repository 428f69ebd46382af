"""Recovery: a killed run's log becomes a valid, indexed MCAP file with all but its last
second of messages."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

from mazebot_lab.geometry import Pose
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import LogReader, load_log, load_topic, read_info
from mazebot_lab.logs.recorder import Recorder
from mazebot_lab.logs.recover import recover
from mazebot_lab.logs.topics import EVENTS, MAGNETOMETER, METADATA_NAME, TRUTH_POSE

META = {"config": "lighting: sunlight\n", "seed": "4"}


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("recover") / "run.mcap"
    with Recorder(path, META) as rec:
        for i in range(4000):
            t = i * 50_000_000
            rec.write(MAGNETOMETER, t, {"x_uT": 1.0 * i, "y_uT": -300.5, "z_uT": 2.0})
            rec.write_pose(t, Pose(0.01 * i, 0.092, 0.0), (i // 18, 0))
            if i % 100 == 0:
                rec.write_event(t, "border_detected", f"cell ({i // 18}, 0)")
    return path


def seeking_read(path: Path) -> tuple[int, dict[str, str], dict[str, dict[str, str]]]:
    """What mcap's seeking reader sees: message count from the summary, schema name per
    topic, metadata records."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.chunk_indexes or summary.statistics.message_count == 0  # indexed
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        return summary.statistics.message_count, schemas, metadata


def test_a_cut_log_recovers_into_an_indexed_file(run_log: Path, tmp_path: Path) -> None:
    raw = run_log.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[: len(raw) * 2 // 3])
    out = tmp_path / "recovered.mcap"
    report = recover(cut, out)
    assert report.truncated
    assert report.messages == read_info(cut).message_count > 0
    count, schemas, metadata = seeking_read(out)
    assert count == report.messages
    assert schemas == {
        MAGNETOMETER: "mazebot_lab.Magnetometer",
        TRUTH_POSE: "mazebot_lab.Pose",
        "/tf": "foxglove.FrameTransform",
        "/scene/trail": "foxglove.SceneUpdate",
        EVENTS: "mazebot_lab.Event",
        "/events/log": "foxglove.Log",
    }
    assert metadata[METADATA_NAME]["seed"] == "4"
    assert metadata[METADATA_NAME]["config"] == META["config"]
    before, after = load_log(cut), load_log(out)
    assert before.keys() == after.keys()
    for topic in before:
        pd.testing.assert_frame_equal(before[topic], after[topic])
    assert report.topic_counts == {t: len(df) for t, df in after.items()}
    assert report.last_log_time_ns == round(after[MAGNETOMETER].index[-1] * 1e9)
    reader = LogReader(out)
    list(reader.records())
    assert reader.truncated is False


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_a_log_cut_anywhere_recovers_into_a_valid_file(run_log: Path, data: st.DataObject) -> None:
    raw = run_log.read_bytes()
    at = data.draw(st.integers(8, len(raw)), label="cut at byte")
    with tempfile.TemporaryDirectory() as tmp:
        cut, out = Path(tmp) / "cut.mcap", Path(tmp) / "out.mcap"
        cut.write_bytes(raw[:at])
        report = recover(cut, out)
        assert report.truncated == (at < len(raw))
        assert seeking_read(out)[0] == report.messages == read_info(cut).message_count


def test_a_complete_log_recovers_unchanged(run_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "copy.mcap"
    report = recover(run_log, out)
    assert not report.truncated
    assert report.topic_counts[MAGNETOMETER] == 4000
    assert report.last_log_time_ns == 3999 * 50_000_000
    assert seeking_read(out)[0] == seeking_read(run_log)[0] == report.messages
    assert "recovered" in report.summary_line() and str(out) in report.summary_line()


def test_recover_refuses_bad_requests_and_leaves_no_half_file(
    run_log: Path, tmp_path: Path
) -> None:
    with pytest.raises(LogError, match="overwrite its input"):
        recover(run_log, run_log)
    with pytest.raises(LogError, match=r"output directory '.*missing' does not exist"):
        recover(run_log, tmp_path / "missing" / "out.mcap")
    text = tmp_path / "notes.txt"
    text.write_text("not a log\n")
    with pytest.raises(LogError, match=r"notes\.txt' is not an MCAP file"):
        recover(text, tmp_path / "out.mcap")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


# --------------------------------------------------------------------------- a killed run

WRITER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from mazebot_lab.logs.recorder import Recorder

    rate_hz = float(sys.argv[2])
    rec = Recorder(Path(sys.argv[1]), {"seed": "0"})
    next_s = time.monotonic()
    while True:
        # log time = the machine's monotonic clock, which the parent shares
        rec.write("/sensors/magnetometer", time.monotonic_ns(),
                  {"x_uT": 1.0, "y_uT": -2.0, "z_uT": 3.0})
        if rec.message_count == 1:
            print("writing", flush=True)
        next_s += 1 / rate_hz
        time.sleep(max(0.0, next_s - time.monotonic()))
    """
)


def test_a_sigkilled_run_keeps_all_but_about_its_last_second(tmp_path: Path) -> None:
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    log = tmp_path / "killed.mcap"
    rate_hz = 1000
    child = subprocess.Popen(
        [sys.executable, str(script), str(log), str(rate_hz)], stdout=subprocess.PIPE
    )
    try:
        assert child.stdout is not None and child.stdout.readline() == b"writing\n"
        started_ns = time.monotonic_ns()
        # Just before the writer's third flush (one a second from its start): the worst case.
        time.sleep(2.95)
        killed_ns = time.monotonic_ns()
    finally:
        child.kill()
        child.wait()
    report = recover(log, tmp_path / "recovered.mcap")
    assert report.truncated
    assert report.last_log_time_ns is not None
    lost_s = (killed_ns - report.last_log_time_ns) / 1e9
    kept = load_topic(tmp_path / "recovered.mcap", MAGNETOMETER)
    kept_s = (report.last_log_time_ns - started_ns) / 1e9
    print(f"kept {len(kept)} messages over {kept_s:.2f} s; lost the last {lost_s:.2f} s")
    assert lost_s <= 1.5
    assert kept.index[0] * 1e9 <= started_ns  # from the very first message on
    assert len(kept) >= 0.8 * rate_hz * kept_s  # and nothing missing in between
