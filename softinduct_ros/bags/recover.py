"""Rebuild a readable, indexed bag from what a killed (or failed) writer left on disk.

For every ``.mcap`` of the bag folder: a file with a valid summary whose chunks all pass their
CRC is kept as it is. Any other file is scanned record by record from the start: schemas,
channels and messages of every complete chunk (zstd or uncompressed, CRC-checked) are copied
into a new file; a chunk that fails to decompress or its CRC is dropped and counted; at the
first truncated or invalid record the scan stops, and the complete messages inside a truncated
last chunk are salvaged (their CRC cannot be checked). The new file is written next to the old
one (``*.mcap.recovering``), fsynced, then the original is renamed to ``*.mcap.orig`` (kept, never
deleted) and the new file takes its name. Finally ``metadata.yaml`` is rewritten for all files.
"""

from __future__ import annotations

import mmap
import os
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Schema

from softinduct_ros.bags.errors import BagConfigError, BagReadError
from softinduct_ros.bags.filesink import DEFAULT_CHUNK_SIZE_BYTES, write_error
from softinduct_ros.bags.mcapfile import McapFile
from softinduct_ros.bags.metadata import (
    FileRecord,
    TopicRecord,
    build_metadata,
    read_metadata,
    write_metadata,
)
from softinduct_ros.bags.reader import MCAP_ERRORS, BagReader, bag_files

__all__ = ["FileRecovery", "RecoveryReport", "recover_bag"]

_MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")
_CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed CRC
_VALID_OPCODES = frozenset(int(op) for op in Opcode)
_Buffer = bytes | mmap.mmap | memoryview


@dataclass(frozen=True)
class FileRecovery:
    """What recovery did to one storage file.

    Attributes:
        path: the (now readable) file.
        original: where the original file was kept, None if it was intact and left alone.
        topic_counts: messages per topic in the readable file.
        bytes_dropped: bytes of the original outside complete, valid records (dropped chunks and
            the truncated tail, including a tail chunk whose messages were salvaged).
        chunks_dropped: complete chunks dropped for a bad CRC or undecodable compression.
        truncated: the original ended inside a record (or had no summary after its data).
        salvaged_messages: messages taken from a truncated last chunk (CRC not checkable).
        unmatched_messages: messages dropped because their channel record was in a dropped
            chunk (they stay in the ``.orig`` file).
    """

    path: Path
    original: Path | None
    topic_counts: dict[str, int]
    bytes_dropped: int = 0
    chunks_dropped: int = 0
    truncated: bool = False
    salvaged_messages: int = 0
    unmatched_messages: int = 0

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-ready mapping."""
        return {
            "path": str(self.path),
            "original": str(self.original) if self.original else None,
            "rebuilt": self.original is not None,
            "topic_counts": dict(self.topic_counts),
            "bytes_dropped": self.bytes_dropped,
            "chunks_dropped": self.chunks_dropped,
            "truncated": self.truncated,
            "salvaged_messages": self.salvaged_messages,
            "unmatched_messages": self.unmatched_messages,
        }


@dataclass(frozen=True)
class RecoveryReport:
    """Outcome of :func:`recover_bag` (per file and totals)."""

    bag: Path
    files: tuple[FileRecovery, ...]
    metadata_path: Path | None

    @property
    def topic_counts(self) -> dict[str, int]:
        """Messages per topic over all files."""
        totals: dict[str, int] = {}
        for item in self.files:
            for topic, count in item.topic_counts.items():
                totals[topic] = totals.get(topic, 0) + count
        return totals

    @property
    def bytes_dropped(self) -> int:
        """Bytes dropped over all files."""
        return sum(f.bytes_dropped for f in self.files)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-ready mapping."""
        return {
            "bag": str(self.bag),
            "metadata": str(self.metadata_path) if self.metadata_path else None,
            "message_count": sum(self.topic_counts.values()),
            "topic_counts": self.topic_counts,
            "bytes_dropped": self.bytes_dropped,
            "files": [f.to_dict() for f in self.files],
        }


# ---------------------------------------------------------------------- record scanning
def _records(buffer: _Buffer, offset: int) -> Iterator[tuple[int, int, int]]:
    """Yield ``(opcode, body_start, body_end)`` of complete, valid records from ``offset`` on.

    Stops silently at the first incomplete record or invalid opcode; a truncated record is
    yielded with ``body_end`` beyond ``len(buffer)`` so the caller can salvage it.
    """
    size = len(buffer)
    while offset + _RECORD_HEAD.size <= size:
        opcode, length = _RECORD_HEAD.unpack_from(buffer, offset)
        if opcode not in _VALID_OPCODES and opcode < 0x80:
            return
        start = offset + _RECORD_HEAD.size
        yield opcode, start, start + length
        offset = start + length


def _chunk_payload(body: bytes, complete: bool) -> bytes:
    """Return the records inside a chunk record body (a prefix of them when truncated).

    Raises:
        ValueError, struct.error, zstandard.ZstdError: corrupt or unsupported chunk.
    """
    _, _, size, crc = _CHUNK_HEAD.unpack_from(body, 0)
    (name_length,) = struct.unpack_from("<I", body, _CHUNK_HEAD.size)
    name_end = _CHUNK_HEAD.size + 4 + name_length
    compression = bytes(body[_CHUNK_HEAD.size + 4 : name_end]).decode()
    data = bytes(body[name_end + 8 :])
    if compression == "zstd":
        data = zstandard.ZstdDecompressor().decompressobj().decompress(data)
    elif compression:
        raise ValueError(f"unsupported chunk compression {compression!r}")
    if complete and (len(data) != size or (crc and zlib.crc32(data) != crc)):
        raise ValueError("chunk size or CRC mismatch")
    return data


def _parse(opcode: int, body: bytes) -> Schema | Channel | Message | None:
    stream = ReadDataStream(BytesIO(body))
    if opcode == Opcode.SCHEMA:
        return Schema.read(stream)
    if opcode == Opcode.CHANNEL:
        return Channel.read(stream)
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    return None


@dataclass
class _Scan:
    """Running state of scanning one damaged file."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    bytes_dropped: int = 0
    chunks_dropped: int = 0
    truncated: bool = True
    salvaged: int = 0
    unmatched: int = 0


def _inner_records(payload: bytes) -> Iterator[Schema | Channel | Message]:
    for opcode, start, end in _records(payload, 0):
        if end <= len(payload) and (record := _parse(opcode, payload[start:end])) is not None:
            yield record


def _chunk_records(scan: _Scan, body: bytes, complete: bool) -> list[Schema | Channel | Message]:
    """Return the records of one chunk; count it as dropped if it is unusable."""
    try:
        records = list(_inner_records(_chunk_payload(body, complete)))
    except MCAP_ERRORS:
        if complete:  # a truncated chunk's bytes are counted with the truncated tail
            scan.chunks_dropped += 1
            scan.bytes_dropped += len(body) + _RECORD_HEAD.size
        return []
    if not complete:
        scan.salvaged += sum(isinstance(r, Message) for r in records)
    return records


def _scan(buffer: _Buffer, scan: _Scan) -> Iterator[Schema | Channel | Message]:
    """Yield the usable schemas, channels and messages of a damaged file, in file order."""
    end = len(_MAGIC)
    for opcode, start, end in _records(buffer, len(_MAGIC)):
        complete = end <= len(buffer)
        body = buffer[start : min(end, len(buffer))]
        if opcode == Opcode.CHUNK:
            yield from _chunk_records(scan, body, complete)
        elif complete and (record := _parse(opcode, body)) is not None:
            yield record
        if not complete:
            scan.bytes_dropped += len(buffer) - start + _RECORD_HEAD.size
            return
        if opcode == Opcode.DATA_END:
            scan.truncated = False
            return
    scan.bytes_dropped += len(buffer) - end


# ---------------------------------------------------------------------- rewriting
def _topic_record(channel: Channel, schema: Schema | None) -> TopicRecord:
    return TopicRecord(
        name=channel.topic,
        msgtype=schema.name if schema else "",
        serialization_format=channel.message_encoding,
        offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
        type_description_hash=channel.metadata.get("topic_type_hash", ""),
    )


class _Copier:
    """Copies scanned records into a new McapFile, mapping channel ids to topics."""

    def __init__(self, target: McapFile, scan: _Scan) -> None:
        self.target = target
        self.scan = scan
        self.topics: dict[int, TopicRecord] = {}

    def add(self, record: Schema | Channel | Message) -> None:
        if isinstance(record, Schema):
            self.scan.schemas[record.id] = record
        elif isinstance(record, Channel):
            self._add_channel(record)
        elif record.channel_id in self.topics:
            topic = self.topics[record.channel_id].name
            self.target.write(
                topic, record.data, record.log_time, record.publish_time, record.sequence
            )
        else:
            self.scan.unmatched += 1

    def _add_channel(self, channel: Channel) -> None:
        if channel.id in self.topics:
            return
        schema = self.scan.schemas.get(channel.schema_id)
        topic = _topic_record(channel, schema)
        self.topics[channel.id] = topic
        definition = schema.data.decode("utf-8", "replace") if schema else ""
        self.target.add_channel(topic, definition, schema.encoding if schema else "")


def _rebuild(path: Path) -> tuple[FileRecovery, list[TopicRecord], FileRecord]:
    """Rewrite the damaged ``path`` from its usable records; keep the original as ``.orig``."""
    original = path.with_name(path.name + ".orig")
    if original.exists():
        msg = f"{original} exists from an earlier recovery; move it out of the bag folder first"
        raise BagConfigError(msg)
    temp = path.with_name(path.name + ".recovering")
    temp.unlink(missing_ok=True)
    scan = _Scan()
    with path.open("rb") as stream, _map(stream, path) as buffer:
        if bytes(buffer[: len(_MAGIC)]) != _MAGIC:
            raise BagReadError(f"{path} is not an MCAP file (bad magic); nothing to recover")
        target = McapFile(temp, compression=True, chunk_size_bytes=DEFAULT_CHUNK_SIZE_BYTES)
        copier = _Copier(target, scan)
        for record in _scan(buffer, scan):
            copier.add(record)
    topics = list(copier.topics.values())
    final = target.record()._replace(path=path.name)
    record = target.finish(build_metadata(topics, [final]))._replace(path=path.name)
    _swap(path, temp, original)
    recovery = FileRecovery(
        path,
        original,
        dict(record.topic_counts),
        scan.bytes_dropped,
        scan.chunks_dropped,
        scan.truncated,
        scan.salvaged,
        scan.unmatched,
    )
    return recovery, topics, record


def _map(stream: Any, path: Path) -> mmap.mmap | memoryview:
    """Memory-map ``stream`` read-only (an empty file maps to an empty buffer)."""
    if os.fstat(stream.fileno()).st_size == 0:
        return memoryview(b"")
    try:
        return mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
    except OSError as err:
        raise BagReadError(f"cannot map {path}: {err}") from err


def _swap(path: Path, temp: Path, original: Path) -> None:
    """Rename ``path`` to ``original`` and ``temp`` to ``path``, then sync the folder."""
    try:
        path.rename(original)
        temp.rename(path)
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as err:
        raise write_error(path, err, "rename recovered file") from err


def _intact(path: Path) -> tuple[FileRecovery, list[TopicRecord], FileRecord] | None:
    """Return the statistics of ``path`` if it is indexed and every chunk passes its CRC."""
    try:
        with BagReader(path, typestore=None) as reader:
            for _ in reader.messages():
                pass
    except BagReadError:
        return None
    topics = [
        TopicRecord(
            t.name,
            t.msgtype,
            t.serialization_format,
            t.offered_qos_profiles,
            t.type_description_hash,
        )
        for t in reader.topics.values()
    ]
    counts = {t.name: t.message_count for t in reader.topics.values()}
    stats = reader.files[0]
    record = FileRecord(path.name, stats.start_ns, stats.end_ns, counts)
    return FileRecovery(path, None, counts), topics, record


def _merge_topics(per_file: list[list[TopicRecord]]) -> list[TopicRecord]:
    merged: dict[str, TopicRecord] = {}
    for topics in per_file:
        for topic in topics:
            merged.setdefault(topic.name, topic)
    return list(merged.values())


def recover_bag(bag: Path | str) -> RecoveryReport:
    """Make every storage file of ``bag`` readable and rewrite its ``metadata.yaml``.

    Args:
        bag: a bag folder (every ``*.mcap`` in it is checked) or one ``.mcap`` file (then no
            ``metadata.yaml`` is written).

    Returns:
        Per-file and total counts of recovered messages and dropped bytes.

    Raises:
        BagReadError: the path is missing, holds no ``.mcap``, or a file is not MCAP at all.
        BagConfigError: an ``.orig`` file from an earlier recovery is in the way.
        BagWriteError: the recovered file or metadata cannot be written.
    """
    bag = Path(bag)
    results = [_intact(path) or _rebuild(path) for path in bag_files(bag, use_metadata=False)]
    metadata_path = None
    if bag.is_dir():
        custom = {**(_old_metadata(bag).get("custom_data") or {}), "softinduct.recovered": "true"}
        information = build_metadata(
            _merge_topics([r[1] for r in results]), [r[2] for r in results], custom
        )
        metadata_path = write_metadata(bag, information)
    return RecoveryReport(bag, tuple(r[0] for r in results), metadata_path)


def _old_metadata(bag: Path) -> dict[str, Any]:
    """Return the bag's old metadata mapping, or {} if it is missing or unreadable."""
    try:
        return read_metadata(bag) or {}
    except BagReadError:
        return {}
