"""Reading logs: MCAP records in file order, and topics as pandas DataFrames.

A log cut short (the process was killed) reads up to its last whole chunk and never
raises; anything that is not an MCAP file raises ``LogError`` naming the file. Loading
is fast because a topic's JSON payloads are joined into one array and parsed once;
Foxglove's protobuf topics are decoded with their schemas and flattened (``flatten.py``).
"""

from __future__ import annotations

import json
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from io import BytesIO
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import lz4.frame  # type: ignore[import-untyped]  # no stubs; mcap depends on it
import numpy as np
import numpy.typing as npt
import yaml
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, Header, Metadata, Schema

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.flatten import protobuf_rows
from mazebot_lab.logs.topics import (
    MESSAGE_ENCODING,
    META_CONFIG,
    META_GIT_COMMIT,
    META_LOG_EPOCH_NS,
    META_SEED,
    META_VERSION,
    METADATA_NAME,
    PROTOBUF,
    SCHEMA_ENCODING,
    object_fields,
    xy_fields,
)

if TYPE_CHECKING:
    import pandas as pd

MCAP_MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")  # opcode, length
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")  # ... channel id, sequence, log time, publish time
_MESSAGE_HEAD_SIZE = _MESSAGE_HEAD.size
# What a damaged tail can raise from mcap's parser, zstd or lz4: the readable part ends there.
_DAMAGE = (McapError, struct.error, ValueError, RuntimeError, zstandard.ZstdError)


class RawMessage(NamedTuple):
    """A message record as stored: times in ns, the payload still encoded."""

    channel_id: int
    sequence: int
    log_time_ns: int
    publish_time_ns: int
    data: bytes


Record = Header | Schema | Channel | RawMessage | Metadata | Attachment


def check_log_file(path: Path) -> None:
    """Raise LogError unless ``path`` is a readable file that starts like an MCAP file."""
    name = str(path)
    try:
        with open(path, "rb") as f:
            head = f.read(len(MCAP_MAGIC))
    except FileNotFoundError:
        raise LogError(f"log file {name!r} does not exist") from None
    except IsADirectoryError:
        raise LogError(f"log file {name!r} is a directory") from None
    except OSError as e:
        raise LogError(f"cannot read log file {name!r}: {e.strerror}") from None
    if not head:
        raise LogError(f"log file {name!r} is empty, not an MCAP file")
    if head != MCAP_MAGIC:
        raise LogError(f"{name!r} is not an MCAP file (it starts with {head!r})")


class LogReader:
    """The records of one MCAP file in file order; ``truncated`` tells, once read, whether
    the file ended (or broke) before its footer."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        check_log_file(self.path)
        self.truncated = False

    def records(self, decode_chunks: bool = True) -> Iterator[Record]:
        """Every record, chunks opened (unless ``decode_chunks`` is False: then the messages
        are skipped, e.g. to read only the metadata)."""
        self.truncated = True
        with open(self.path, "rb") as f:
            data = f.read()
        # mcap's StreamReader also decodes every message index, which costs as much as the
        # messages themselves; this loop skips them and reads the rest with mcap's records.
        size = len(data)
        offset = len(MCAP_MAGIC)
        try:
            while offset + 9 <= size:
                opcode, length = _RECORD_HEAD.unpack_from(data, offset)
                end = offset + 9 + length
                if end > size:
                    return  # cut inside this record
                if opcode == Opcode.CHUNK:
                    if decode_chunks:
                        yield from _chunk_records(Chunk.read(_stream(data, offset, end)))
                elif opcode == Opcode.MESSAGE:
                    if decode_chunks:
                        yield _raw_message(data, offset, end)
                elif opcode == Opcode.FOOTER:
                    # Finished only with the closing magic that seeking readers look for.
                    self.truncated = data[end : end + len(MCAP_MAGIC)] != MCAP_MAGIC
                    return
                else:
                    record_type = _PLAIN_RECORDS.get(opcode)
                    if record_type is not None:
                        yield record_type.read(_stream(data, offset, end))
                offset = end
        except _DAMAGE:
            return


_PLAIN_RECORDS: dict[int, type[Header | Schema | Channel | Metadata | Attachment]] = {
    Opcode.HEADER: Header,
    Opcode.SCHEMA: Schema,
    Opcode.CHANNEL: Channel,
    Opcode.METADATA: Metadata,
    Opcode.ATTACHMENT: Attachment,
}


def _stream(data: bytes, offset: int, end: int) -> ReadDataStream:
    """The body of the record at ``offset``, for mcap's record readers."""
    return ReadDataStream(BytesIO(data[offset + 9 : end]))


def _raw_message(data: bytes, offset: int, end: int) -> RawMessage:
    _, _, channel_id, sequence, log_time, publish_time = _MESSAGE_HEAD.unpack_from(data, offset)
    return RawMessage(
        channel_id, sequence, log_time, publish_time, data[offset + _MESSAGE_HEAD_SIZE : end]
    )


def _chunk_records(chunk: Chunk) -> list[Schema | Channel | RawMessage]:
    """A chunk's schemas, channels and messages; all of them or (damaged) none."""
    if chunk.compression == "zstd":
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "lz4":
        data = lz4.frame.decompress(chunk.data)
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise McapError(f"unknown chunk compression {chunk.compression!r}")
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        raise McapError("chunk crc mismatch")
    out: list[Schema | Channel | RawMessage] = []
    size = len(data)
    offset = 0
    while offset < size:
        opcode, length = _RECORD_HEAD.unpack_from(data, offset)
        end = offset + 9 + length
        if end > size:
            raise McapError(f"record of {length} bytes overruns its chunk")
        if opcode == Opcode.MESSAGE:
            out.append(_raw_message(data, offset, end))
        elif opcode == Opcode.SCHEMA:
            out.append(Schema.read(_stream(data, offset, end)))
        elif opcode == Opcode.CHANNEL:
            out.append(Channel.read(_stream(data, offset, end)))
        offset = end
    return out


# --------------------------------------------------------------------------- topics


@dataclass
class _TopicMessages:
    message_encoding: str
    schema: Schema | None
    log_times_ns: list[int] = field(default_factory=list)
    payloads: list[bytes] = field(default_factory=list)


def _epoch_ns(metadata: Metadata) -> int:
    """The log epoch of a mazebot_lab metadata record (0 for logs older than epochs)."""
    try:
        return int(metadata.metadata.get(META_LOG_EPOCH_NS, "0"))
    except ValueError:
        return 0


def _read_topics(
    path: Path | str, wanted: Iterable[str] | None
) -> tuple[dict[str, _TopicMessages], int]:
    """The messages of each topic, and the log's epoch (ns)."""
    reader = LogReader(path)
    epoch = 0
    wanted_set = None if wanted is None else set(wanted)
    schemas: dict[int, Schema] = {}
    by_channel: dict[int, _TopicMessages | None] = {}  # None: a topic not asked for
    topics: dict[str, _TopicMessages] = {}
    for record in reader.records():
        if type(record) is RawMessage:
            messages = by_channel.get(record.channel_id)
            if messages is not None:
                messages.log_times_ns.append(record.log_time_ns)
                messages.payloads.append(record.data)
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Metadata) and record.name == METADATA_NAME:
            epoch = _epoch_ns(record)
        elif isinstance(record, Channel):
            if wanted_set is not None and record.topic not in wanted_set:
                by_channel[record.id] = None
                continue
            # Several channels on one topic (other writers do that) load as one table.
            messages = topics.get(record.topic)
            if messages is None:
                messages = _TopicMessages(record.message_encoding, schemas.get(record.schema_id))
                topics[record.topic] = messages
            by_channel[record.id] = messages
    return topics, epoch


LOADABLE = (MESSAGE_ENCODING, PROTOBUF)


def _frame(
    path: Path | str, topic: str, messages: _TopicMessages, epoch_ns: int, images: bool = False
) -> pd.DataFrame:
    # Imported here: pandas takes about 0.3 s to import, and a run that only records
    # (it imports this package for the recorder) never needs it.
    import pandas as pd

    times_s = (np.asarray(messages.log_times_ns, dtype=np.int64) - epoch_ns) / 1e9
    if messages.message_encoding == PROTOBUF:
        times, rows = protobuf_rows(
            path, topic, messages.schema, times_s, messages.payloads, images
        )
        df = pd.DataFrame.from_records(rows, index=pd.Index(times, name="t_s"))
        return df if df.index.is_monotonic_increasing else df.sort_index(kind="stable")
    if messages.message_encoding != MESSAGE_ENCODING:
        raise LogError(
            f"topic {topic!r} in {str(path)!r} has message encoding "
            f"{messages.message_encoding!r}; only {' and '.join(LOADABLE)} load into pandas"
        )
    try:
        rows = json.loads(b"[" + b",".join(messages.payloads) + b"]")
    except ValueError as e:
        raise LogError(f"messages on {topic!r} in {str(path)!r} are not valid JSON: {e}") from None
    index = pd.Index(times_s, name="t_s")
    if rows and not all(isinstance(r, dict) for r in rows):
        df = pd.DataFrame({"value": rows}, index=index)
    else:
        df = pd.DataFrame.from_records(rows, index=index) if rows else pd.DataFrame(index=index)
    # The index is the log time; a payload's own t_s repeats it for readability.
    df = df.drop(columns="t_s", errors="ignore")
    schema = _json_schema(messages.schema)
    for name in xy_fields(schema):
        if name in df.columns:
            df = _split_pair(df, name)
    df = _split_objects(df, object_fields(schema))
    if not df.index.is_monotonic_increasing:
        df = df.sort_index(kind="stable")
    return df


def _json_schema(schema: Schema | None) -> dict[str, Any]:
    """A JSON topic's schema as a dict (empty when it has none, or none that parses)."""
    if schema is None or schema.encoding != SCHEMA_ENCODING:
        return {}
    try:
        parsed = json.loads(schema.data)
    except ValueError:
        return {}
    return parsed if isinstance(parsed, dict) else {}


def _split_objects(df: pd.DataFrame, names: tuple[str, ...]) -> pd.DataFrame:
    """A column of objects (``/link``'s ``payload``) becomes a column per field,
    ``payload_seq``, ``payload_td_us``, ... where it was, absent (NA) in a row whose object
    has no such field; whole numbers stay whole (pandas' nullable Int64). A value that is not
    an object (a raw text payload) stays in the column itself, which is kept only if it
    holds one."""
    import pandas as pd

    for name in names:
        if name not in df.columns:
            continue
        values = df[name].tolist()
        is_object = [isinstance(v, dict) for v in values]
        if not any(is_object):
            continue
        parts = pd.DataFrame.from_records(
            [v if o else {} for v, o in zip(values, is_object, strict=True)], index=df.index
        )
        rest = [None if o else v for v, o in zip(values, is_object, strict=True)]
        at = df.columns.get_loc(name)
        df = df.drop(columns=name)
        if any(v is not None for v in rest):
            df.insert(at, name, pd.Series(_objects(rest), dtype=object, index=df.index))
            at += 1
        samples: dict[str, Any] = {}  # each field's first value, as the JSON gave it
        for v in values:
            if isinstance(v, dict):
                for key, value in v.items():
                    if value is not None:
                        samples.setdefault(key, value)
                if len(samples) == len(parts.columns):
                    break
        for i, key in enumerate(parts.columns):
            column = parts[key]
            sample = samples.get(key)
            if isinstance(sample, int) and not isinstance(sample, bool):
                column = column.astype("Int64")  # from float64 where a row lacks the field
            elif column.dtype == object:
                column = column.where(column.notna(), None)
            df.insert(at + i, f"{name}_{key}", column)
    return df


def _objects(values: list[Any]) -> npt.NDArray[np.object_]:
    """``values`` as an array of Python objects: a list stays one value, None stays None
    (put in a Series of dtype object: pandas 3 would make strings and None a str column)."""
    column = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        column[i] = v
    return column


def _split_pair(df: pd.DataFrame, name: str) -> pd.DataFrame:
    """``cell`` [x, y] becomes ``cell_x`` and ``cell_y`` where it was."""
    values = df[name].tolist()
    if not all(isinstance(v, list) and len(v) == 2 for v in values):
        return df  # another writer's data: leave it as it is
    at = df.columns.get_loc(name)
    pairs = np.asarray(values)
    df = df.drop(columns=name)
    df.insert(at, f"{name}_x", pairs[:, 0])
    df.insert(at + 1, f"{name}_y", pairs[:, 1])
    return df


def load_log(
    path: Path | str, topics: Iterable[str] | None = None, images: bool = False
) -> dict[str, pd.DataFrame]:
    """Every topic (or those named) as a DataFrame indexed by sim time ``t_s`` (s: log time
    less the log's epoch).

    JSON topics' columns are the message fields as recorded (units in their names); ``cell``
    [x, y] becomes ``cell_x``, ``cell_y``. Foxglove's topics are flattened (``flatten.py``):
    ``/camera/image`` has each frame's format and size in bytes, and with ``images`` also an
    ``image`` column of its pixels (numpy arrays).
    Topics in other encodings are left out, and so, when no topics are named, are protobuf
    topics whose schema does not load.
    """
    found, epoch = _read_topics(path, topics)
    frames = {}
    for topic, messages in found.items():
        if messages.message_encoding not in LOADABLE:
            continue
        try:
            frames[topic] = _frame(path, topic, messages, epoch, images)
        except LogError:
            if topics is not None or messages.message_encoding != PROTOBUF:
                raise
            # another program's protobuf topic whose schema does not load: left out of
            # "every topic" (load_topic names the fault)
    return frames


def load_topic(path: Path | str, topic: str, images: bool = False) -> pd.DataFrame:
    """One topic as a DataFrame (see ``load_log``); LogError if the log does not have it."""
    found, epoch = _read_topics(path, [topic])
    if topic not in found:
        present = read_info(path).topics
        raise LogError(
            f"topic {topic!r} is not in {str(path)!r}; topics present: "
            f"{', '.join(present) if present else 'none'}"
        )
    return _frame(path, topic, found[topic], epoch, images)


# --------------------------------------------------------------------------- metadata and info


def read_metadata(path: Path | str) -> dict[str, dict[str, str]]:
    """Every metadata record by name (a mazebot_lab log has ``mazebot_lab``)."""
    reader = LogReader(path)
    return {
        r.name: dict(r.metadata)
        for r in reader.records(decode_chunks=False)
        if isinstance(r, Metadata)
    }


def require_mazebot_log(path: Path | str) -> dict[str, str]:
    """The ``mazebot_lab`` metadata record (config, seed, version, git commit); LogError
    naming the file if it is an MCAP file from some other program."""
    metadata = read_metadata(path).get(METADATA_NAME)
    if metadata is None:
        raise LogError(
            f"{str(path)!r} is not a mazebot_lab log (it has no {METADATA_NAME!r} metadata record)"
        )
    return metadata


@dataclass(frozen=True)
class LogInfo:
    """What ``python -m mazebot_lab.logs info`` shows. Times in ns (log time)."""

    path: Path
    topics: dict[str, int]  # messages per topic, in order of appearance
    schema_names: dict[str, str]  # per topic
    start_ns: int | None
    end_ns: int | None
    metadata: dict[str, dict[str, str]]
    truncated: bool

    @property
    def message_count(self) -> int:
        return sum(self.topics.values())

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9

    @property
    def mazebot(self) -> dict[str, str] | None:
        return self.metadata.get(METADATA_NAME)

    @property
    def epoch_ns(self) -> int:
        """Log time of sim time 0 (0 for logs from other programs or older versions)."""
        meta = self.mazebot
        return 0 if meta is None else _epoch_ns(Metadata(METADATA_NAME, meta))


def read_info(path: Path | str) -> LogInfo:
    """Topics with message counts, time span and metadata; a truncated log up to its last
    whole chunk."""
    reader = LogReader(path)
    schemas: dict[int, str] = {}
    channel_topic: dict[int, str] = {}
    counts: dict[str, int] = {}
    schema_names: dict[str, str] = {}
    metadata: dict[str, dict[str, str]] = {}
    start: int | None = None
    end: int | None = None
    for record in reader.records():
        if type(record) is RawMessage:
            topic = channel_topic.get(record.channel_id)
            if topic is None:
                continue
            counts[topic] += 1
            t = record.log_time_ns
            start = t if start is None or t < start else start
            end = t if end is None or t > end else end
        elif isinstance(record, Schema):
            schemas[record.id] = record.name
        elif isinstance(record, Channel):
            channel_topic[record.id] = record.topic
            counts.setdefault(record.topic, 0)
            schema_names.setdefault(record.topic, schemas.get(record.schema_id, ""))
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
    return LogInfo(reader.path, counts, schema_names, start, end, metadata, reader.truncated)


def describe(info: LogInfo, whole_config: bool = False) -> str:
    """A human-readable account of a log: the text of ``logs info``. The config is one line
    of the options chosen unless ``whole_config``."""
    lines = [f"{info.path}: " + _kind(info)]
    if info.truncated:
        lines.append("  truncated: read up to its last whole chunk (see `logs recover`)")
    if info.start_ns is None or info.end_ns is None:
        lines.append("  no messages")
    else:
        epoch = info.epoch_ns
        since = ""
        if epoch:
            date = datetime.fromtimestamp(epoch // 10**9, UTC).isoformat().replace("+00:00", "Z")
            since = f" (sim time: log time less the epoch {date})"
        start_s, end_s = (info.start_ns - epoch) / 1e9, (info.end_ns - epoch) / 1e9
        lines.append(
            f"  start {start_s:.3f} s, end {end_s:.3f} s, duration {info.duration_s:.3f} s, "
            f"{info.message_count} messages{since}"
        )
    width = max((len(t) for t in info.topics), default=0)
    for topic, count in info.topics.items():
        schema = info.schema_names.get(topic, "")
        lines.append(f"  {topic:<{width}}  {count:>9}  {schema}")
    config = (info.mazebot or {}).get(META_CONFIG)
    if config and whole_config:
        lines.append("  config:")
        lines.extend(f"    {line}" for line in config.rstrip("\n").splitlines())
    elif config:
        lines.append(f"  config: {_chosen_options(config)} (--config for all of it)")
    return "\n".join(lines)


def _chosen_options(config_yaml: str) -> str:
    """``maze lab3, lighting office, ...``: the name of each group's option, and the seed."""
    try:
        config = yaml.safe_load(config_yaml)
    except yaml.YAMLError:
        return "not readable YAML"
    if not isinstance(config, dict):
        return "not a mapping"
    chosen = [
        f"{group} {value['name']}"
        for group, value in config.items()
        if isinstance(value, dict) and isinstance(value.get("name"), str)
    ]
    chosen += [f"{key} {config[key]}" for key in ("seed", "dry_run", "live") if key in config]
    return ", ".join(chosen) or "no options named"


def _kind(info: LogInfo) -> str:
    meta = info.mazebot
    if meta is None:
        return f"not a mazebot_lab log (no {METADATA_NAME!r} metadata record)"
    details = [f"version {meta.get(META_VERSION, '?')}"]
    if META_GIT_COMMIT in meta:
        details.append(f"commit {meta[META_GIT_COMMIT][:12]}")
    if META_SEED in meta:
        details.append(f"seed {meta[META_SEED]}")
    return "mazebot_lab log, " + ", ".join(details)
