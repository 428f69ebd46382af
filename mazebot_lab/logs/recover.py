"""Recovery: a valid, indexed MCAP file from a truncated one (a run that was killed).

Everything up to the input's last whole chunk is kept: schemas, channels, messages (in
file order, with their times and sequence numbers), metadata and attachments.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Attachment, Channel, Header, Metadata, Schema
from mcap.writer import CompressionType, Writer

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import LogReader, RawMessage

CHUNK_SIZE = 64 * 1024


@dataclass(frozen=True)
class RecoverReport:
    """What ``recover`` kept. Times in ns (log time)."""

    in_path: Path
    out_path: Path
    messages: int
    topic_counts: dict[str, int]
    last_log_time_ns: int | None
    truncated: bool  # the input ended before its footer

    def summary_line(self) -> str:
        state = "truncated" if self.truncated else "complete"
        last = (
            "no messages"
            if self.last_log_time_ns is None
            else (f"up to log time {self.last_log_time_ns / 1e9:.3f} s")
        )
        return (
            f"recovered {self.messages} messages on {len(self.topic_counts)} topics, {last}, "
            f"from {state} {self.in_path} into {self.out_path}"
        )


def recover(in_path: Path | str, out_path: Path | str) -> RecoverReport:
    """Copy what can be read of ``in_path`` into a new, finished MCAP file at ``out_path``."""
    source, target = Path(in_path), Path(out_path)
    reader = LogReader(source)  # raises LogError unless the input is an MCAP file
    if target.exists() and target.resolve() == source.resolve():
        raise LogError(f"recover would overwrite its input {str(source)!r}; name another output")
    if not target.parent.is_dir():
        raise LogError(f"output directory {str(target.parent)!r} does not exist")
    # Written beside the target and renamed at the end: a failed recovery leaves no half file.
    partial = target.with_name(target.name + ".partial")
    try:
        with open(partial, "wb") as f:
            writer = Writer(f, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
            report = _copy(reader, writer, source, target)
            writer.finish()  # type: ignore[no-untyped-call]
        os.replace(partial, target)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    return report


def _copy(reader: LogReader, writer: Writer, source: Path, target: Path) -> RecoverReport:
    schema_ids: dict[int, int] = {0: 0}  # input id -> output id; 0 means "no schema"
    channel_ids: dict[int, int] = {}
    channel_topics: dict[int, str] = {}
    counts: dict[str, int] = {}
    last: int | None = None
    started = False
    for record in reader.records():
        if not started:
            # The header comes first in any file that has one; keep its profile and library.
            if isinstance(record, Header):
                writer.start(profile=record.profile, library=record.library)
                started = True
                continue
            writer.start()
            started = True
        if type(record) is RawMessage:
            channel = channel_ids.get(record.channel_id)
            if channel is None:
                continue  # its channel record was lost: the message cannot be decoded
            writer.add_message(
                channel, record.log_time_ns, record.data, record.publish_time_ns, record.sequence
            )
            counts[channel_topics[record.channel_id]] += 1
            last = record.log_time_ns if last is None else max(last, record.log_time_ns)
        elif isinstance(record, Schema):
            schema_ids[record.id] = writer.register_schema(
                record.name, record.encoding, record.data
            )
        elif isinstance(record, Channel):
            if record.schema_id not in schema_ids:
                continue  # its schema was lost
            channel_ids[record.id] = writer.register_channel(
                record.topic, record.message_encoding, schema_ids[record.schema_id], record.metadata
            )
            channel_topics[record.id] = record.topic
            counts.setdefault(record.topic, 0)
        elif isinstance(record, Metadata):
            writer.add_metadata(record.name, dict(record.metadata))
        elif isinstance(record, Attachment):
            writer.add_attachment(
                record.create_time, record.log_time, record.name, record.media_type, record.data
            )
    if not started:
        writer.start()
    return RecoverReport(source, target, sum(counts.values()), counts, last, reader.truncated)
