"""Bulk access to the chunks of indexed MCAP files: message tables as numpy arrays, raw chunk bytes.

:meth:`BagReader.messages` builds one Python object per message (a few us each). For whole-bag
passes (``bag reprocess``) this module reads a chunk record, decompresses it once and locates
its messages from the chunk's message index records (``(log_time, offset)`` pairs, read with
one ``np.frombuffer`` per channel), checking each located record (opcode, channel, log time,
length) against the chunk, so a corrupted chunk is a :class:`BagReadError`, not wrong data. A
chunk without message indexes is walked record by record.

:func:`iter_blocks` merges the chunks of all files into blocks of messages in log-time order
(ties: file, chunk, position, as :meth:`BagReader.messages` orders them), with bounded memory:
a block holds the messages older than the start of the next unread chunk, so overlapping chunks
are merged correctly.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, NamedTuple

import lz4.frame
import numpy as np
import zstandard
from mcap.records import ChunkIndex
from mcap.summary import Summary
from numpy.typing import NDArray

from softinduct_ros.bags.errors import BagReadError

__all__ = ["Block", "ChunkMessages", "RawChunk", "gather_rows", "iter_blocks", "read_chunk"]

_MESSAGE = 0x05
_MESSAGE_INDEX = 0x07
_CHUNK = 0x06
#: Bytes of a message record before its data: opcode, length, channel, sequence, log and publish time.
MESSAGE_HEADER_BYTES = 31
_RECORD = struct.Struct("<BQ")
_CHUNK_HEAD = struct.Struct("<BQQQQI")
_PAIRS = np.dtype([("log_time", "<u8"), ("offset", "<u8")])


class RawChunk(NamedTuple):
    """One chunk as stored: its record and message index records (bytes, for a verbatim copy)."""

    file_index: int
    index: ChunkIndex
    data: bytes


class ChunkMessages(NamedTuple):
    """The messages of one chunk, in record order.

    Attributes:
        records: the decompressed chunk records, uint8.
        channel_id: per message, (M,) uint16.
        log_time_ns: (M,) int64.
        record_offset: offset of each message record in ``records``, (M,) int64.
        data_length: CDR bytes of each message, (M,) int64 (data starts 31 bytes past the offset).
    """

    records: NDArray[np.uint8]
    channel_id: NDArray[np.uint16]
    log_time_ns: NDArray[np.int64]
    record_offset: NDArray[np.int64]
    data_length: NDArray[np.int64]


def _corrupt(path: Path, detail: str) -> BagReadError:
    return BagReadError(f"cannot read {path}: {detail} (corrupted or not an MCAP bag file?)")


def _decompress(path: Path, compression: str, data: bytes, size: int) -> bytes:
    try:
        if compression == "zstd":
            return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        if compression == "lz4":
            return lz4.frame.decompress(data)
    except (zstandard.ZstdError, RuntimeError) as err:
        raise _corrupt(path, f"chunk does not decompress ({err})") from err
    if compression in ("", "none"):
        return data
    raise _corrupt(path, f"unsupported chunk compression {compression!r}")


def _chunk_records(path: Path, raw: bytes, index: ChunkIndex) -> bytes:
    """Decompress the chunk record at the start of ``raw`` and check its size and CRC."""
    if len(raw) < _CHUNK_HEAD.size + 4 or raw[0] != _CHUNK:
        raise _corrupt(path, f"no chunk record at offset {index.chunk_start_offset}")
    _, _, _, _, size, crc = _CHUNK_HEAD.unpack_from(raw)
    (name_length,) = struct.unpack_from("<I", raw, _CHUNK_HEAD.size)
    start = _CHUNK_HEAD.size + 4 + name_length + 8
    compression = raw[_CHUNK_HEAD.size + 4:start - 8].decode("utf-8", "replace")
    (length,) = struct.unpack_from("<Q", raw, start - 8)
    records = _decompress(path, compression, raw[start:start + length], size)
    if len(records) != size or (crc and zlib.crc32(records) != crc):
        raise _corrupt(path, f"chunk at offset {index.chunk_start_offset} fails its size or CRC check")
    return records


def _indexed_messages(raw: bytes, index: ChunkIndex) -> tuple[NDArray, NDArray, NDArray]:
    """(channel, log_time, offset) from the message index records after the chunk, in record order."""
    channels, times, offsets = [], [], []
    for channel_id, position in index.message_index_offsets.items():
        at = position - index.chunk_start_offset
        if raw[at] != _MESSAGE_INDEX:
            raise ValueError(f"no message index record at offset {position}")
        (size,) = struct.unpack_from("<I", raw, at + 9 + 2)
        pairs = np.frombuffer(raw, _PAIRS, size // _PAIRS.itemsize, at + 9 + 6)
        channels.append(np.full(len(pairs), channel_id, np.uint16))
        times.append(pairs["log_time"].astype(np.int64))
        offsets.append(pairs["offset"].astype(np.int64))
    if not channels:
        return np.zeros(0, np.uint16), np.zeros(0, np.int64), np.zeros(0, np.int64)
    offset = np.concatenate(offsets)
    order = np.argsort(offset, kind="stable")
    return np.concatenate(channels)[order], np.concatenate(times)[order], offset[order]


def _walked_messages(records: bytes) -> tuple[NDArray, NDArray, NDArray]:
    """(channel, log_time, offset) by walking the records (a chunk without message indexes)."""
    channels, times, offsets = [], [], []
    at = 0
    while at < len(records):
        opcode, length = _RECORD.unpack_from(records, at)
        if opcode == _MESSAGE:
            channel, _, log_time = struct.unpack_from("<HIQ", records, at + 9)
            channels.append(channel)
            times.append(log_time)
            offsets.append(at)
        at += 9 + length
    return np.array(channels, np.uint16), np.array(times, np.int64), np.array(offsets, np.int64)


def gather_rows(buffer: NDArray[np.uint8], starts: NDArray[np.int64], width: int) -> NDArray[np.uint8]:
    """``buffer[starts[i]:starts[i] + width]`` for every i, as an (N, width) matrix (a copy)."""
    view = memoryview(buffer)
    joined = b"".join([view[a:a + width] for a in starts.tolist()])
    return np.frombuffer(joined, np.uint8).reshape(len(starts), width)


def _check_records(path: Path, records: NDArray[np.uint8], channel: NDArray, log_time: NDArray,
                   offset: NDArray) -> NDArray[np.int64]:
    """Check each located record against the chunk; return the data lengths."""
    if len(offset) and (offset.min() < 0 or offset.max() + MESSAGE_HEADER_BYTES > len(records)):
        raise _corrupt(path, "a message index points outside its chunk")
    head = gather_rows(records, offset, MESSAGE_HEADER_BYTES)
    length = head[:, 1:9].copy().view("<u8").ravel().astype(np.int64) - 22
    ok = (head[:, 0] == _MESSAGE) & (head[:, 9:11].copy().view("<u2").ravel() == channel) \
        & (head[:, 15:23].copy().view("<u8").ravel().astype(np.int64) == log_time) & (length >= 0) \
        & (offset + MESSAGE_HEADER_BYTES + length <= len(records))
    if not np.all(ok):
        raise _corrupt(path, f"message record at chunk offset {int(offset[~ok][0])} does not match its index")
    return length


def read_chunk(stream: IO[bytes], path: Path, file_index: int, index: ChunkIndex
               ) -> tuple[RawChunk, ChunkMessages]:
    """Read one chunk (record + message indexes) and locate its messages.

    Raises:
        BagReadError: the chunk is truncated, does not decompress, fails its CRC, or its
            message indexes do not match its records.
    """
    try:
        stream.seek(index.chunk_start_offset)
        raw = stream.read(index.chunk_length + index.message_index_length)
        if len(raw) != index.chunk_length + index.message_index_length:
            raise ValueError("file ends inside a chunk")
        records_bytes = _chunk_records(path, raw, index)
        found = _indexed_messages(raw, index) if index.message_index_offsets else _walked_messages(records_bytes)
    except (ValueError, IndexError, struct.error, OSError) as err:
        raise _corrupt(path, f"chunk at offset {index.chunk_start_offset}: {err}") from err
    records = np.frombuffer(records_bytes, np.uint8)
    length = _check_records(path, records, *found)
    return RawChunk(file_index, index, raw), ChunkMessages(records, *found, length)


class Block(NamedTuple):
    """Messages older than the next unread chunk, in log-time order, and the chunks read for them.

    Attributes:
        chunks: chunks read since the previous block (each exactly once over the run).
        buffer: the records of every chunk the messages lie in, concatenated, uint8.
        file_index, channel_id, log_time_ns: per message, (M,).
        data_offset, data_length: the message's CDR bytes in ``buffer``, (M,) int64.
        record_offset: the message record in ``buffer`` (31 bytes before the data), (M,) int64.
    """

    chunks: list[tuple[RawChunk, ChunkMessages]]
    buffer: NDArray[np.uint8]
    file_index: NDArray[np.int64]
    channel_id: NDArray[np.uint16]
    log_time_ns: NDArray[np.int64]
    data_offset: NDArray[np.int64]
    data_length: NDArray[np.int64]

    @property
    def record_offset(self) -> NDArray[np.int64]:
        """Offsets of the message records in ``buffer``."""
        return self.data_offset - MESSAGE_HEADER_BYTES


class _Pending(NamedTuple):
    file_index: int
    chunk_offset: int
    messages: ChunkMessages
    rows: NDArray[np.int64]  # the messages not yet emitted


def _ordered_chunks(summaries: Sequence[Summary]) -> list[tuple[int, ChunkIndex]]:
    chunks = [(i, c) for i, summary in enumerate(summaries) for c in summary.chunk_indexes]
    return sorted(chunks, key=lambda item: (item[1].message_start_time, item[0], item[1].chunk_start_offset))


def _cat(arrays: list[NDArray], dtype: type) -> NDArray:
    return np.concatenate(arrays) if arrays else np.zeros(0, dtype)


def _emit(pending: list[_Pending], horizon_ns: int | None, chunks: list[tuple[RawChunk, ChunkMessages]]
          ) -> tuple[Block, list[_Pending]]:
    """The pending messages older than ``horizon_ns`` (None: all) as a block; the rest stays pending."""
    parts, kept, buffers, base = [], [], [], 0
    for entry in pending:
        m, rows = entry.messages, entry.rows
        later = np.zeros(len(rows), bool) if horizon_ns is None else m.log_time_ns[rows] >= horizon_ns
        if not np.all(later):
            parts.append((entry, rows[~later], base))
            buffers.append(m.records)
            base += len(m.records)
        if np.any(later):
            kept.append(entry._replace(rows=rows[later]))
    log_time = _cat([e.messages.log_time_ns[r] for e, r, _ in parts], np.int64)
    file_index = _cat([np.full(len(r), e.file_index) for e, r, _ in parts], np.int64)
    chunk = _cat([np.full(len(r), e.chunk_offset) for e, r, _ in parts], np.int64)
    position = _cat([r for _, r, _ in parts], np.int64)
    order = np.lexsort((position, chunk, file_index, log_time))  # BagReader.messages' order
    channel = _cat([e.messages.channel_id[r] for e, r, _ in parts], np.uint16)
    data = _cat([e.messages.record_offset[r] + (b + MESSAGE_HEADER_BYTES) for e, r, b in parts], np.int64)
    length = _cat([e.messages.data_length[r] for e, r, _ in parts], np.int64)
    block = Block(chunks, _cat(buffers, np.uint8), file_index[order], channel[order], log_time[order], data[order],
                  length[order])
    return block, kept


def iter_blocks(streams: Sequence[IO[bytes]], paths: Sequence[Path], summaries: Sequence[Summary],
                block_messages: int = 100_000) -> Iterator[Block]:
    """Yield the files' messages in log-time order, about ``block_messages`` at a time (see module docstring).

    Raises:
        BagReadError: a chunk is corrupted (see :func:`read_chunk`).
    """
    ordered = _ordered_chunks(summaries)
    pending: list[_Pending] = []
    read: list[tuple[RawChunk, ChunkMessages]] = []
    count = 0
    for k, (file_index, index) in enumerate(ordered):
        raw, messages = read_chunk(streams[file_index], paths[file_index], file_index, index)
        read.append((raw, messages))
        pending.append(_Pending(file_index, index.chunk_start_offset, messages, np.arange(len(messages.log_time_ns))))
        count += len(messages.log_time_ns)
        if count >= block_messages and k + 1 < len(ordered):
            block, pending = _emit(pending, ordered[k + 1][1].message_start_time, read)
            read, count = [], sum(len(p.rows) for p in pending)
            yield block
    yield _emit(pending, None, read)[0]
