"""An MCAP file (rosbag2 ``ros2`` profile) written from whole chunks: copied ones and ones built from arrays.

Every MCAP file we write goes through it: :class:`~softinduct_ros.bags.mcapfile.McapFile` (the
recorder's and recovery's files) hands it the message records it buffered, chunk by chunk, and
``bag reprocess``

- copies the input's chunks verbatim (record and message indexes, compression kept) when the
  output uses the input's schema and channel ids: :meth:`ChunkFileWriter.copy_chunk`;
- writes the recomputed messages as complete message records assembled with numpy
  (:meth:`ChunkFileWriter.write_records`), cut into chunks of about ``chunk_size_bytes``, each
  with its message indexes.

Copied and new chunks overlap in log time; MCAP allows it and both the ``mcap`` library and
rosbags merge overlapping chunks by log time (tested). The summary (schemas, channels,
statistics, chunk indexes, the ``rosbag2`` metadata record's index, summary offsets) and the
footer's CRC are written by :meth:`ChunkFileWriter.finish`.
"""

from __future__ import annotations

import itertools
import zlib
from collections import Counter
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import LIBRARY_IDENTIFIER
from numpy.typing import NDArray

from softinduct_ros import __version__
from softinduct_ros.bags.filesink import DEFAULT_CHUNK_SIZE_BYTES, FileSink

__all__ = ["MCAP_MAGIC", "ChunkFileWriter"]

MCAP_MAGIC = b"\x89MCAP0\r\n"
_LIBRARY = f"softinduct-{__version__}; {LIBRARY_IDENTIFIER}"
_INDEX_PAIR = np.dtype([("log_time", "<u8"), ("offset", "<u8")])


class ChunkFileWriter:
    """Write one ``.mcap`` file chunk by chunk.

    Args:
        path: file to create (must not exist).
        compression: ``"zstd"`` or ``""`` for the chunks built here.
        chunk_size_bytes: uncompressed size of a built chunk (records are not split).

    Raises:
        BagWriteError: the file cannot be created or written.
    """

    def __init__(self, path: Path, *, compression: str, chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES) -> None:
        self.path = path
        self._sink = FileSink(path)
        self._compression = compression
        self._compressor = zstandard.ZstdCompressor() if compression == "zstd" else None
        self._chunk_size = chunk_size_bytes
        self._crc = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._counts: Counter[int] = Counter()
        self._start_ns: int | None = None
        self._end_ns = 0
        self._metadata: list[MetadataIndex] = []
        self._write(MCAP_MAGIC)
        self._record(Header(profile="ros2", library=_LIBRARY))

    # ------------------------------------------------------------------ low level
    def _write(self, data: bytes | memoryview) -> None:
        self._crc = zlib.crc32(data, self._crc)
        self._sink.write(data)

    def _record(self, record: Schema | Channel | Header | Metadata) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._write(builder.end())

    def _span(self, start_ns: int, end_ns: int, counts: Mapping[int, int]) -> None:
        self._start_ns = start_ns if self._start_ns is None else min(self._start_ns, start_ns)
        self._end_ns = max(self._end_ns, end_ns)
        self._counts.update(counts)

    # ------------------------------------------------------------------ content
    @property
    def size_bytes(self) -> int:
        """Bytes written to the file so far."""
        return self._sink.tell()

    @property
    def message_counts(self) -> dict[int, int]:
        """Messages written per channel id."""
        return dict(self._counts)

    @property
    def time_span_ns(self) -> tuple[int, int]:
        """(earliest, latest) log time written, ns ((0, 0) while empty)."""
        return (self._start_ns or 0, self._end_ns)

    def add_schema(self, schema: Schema) -> None:
        """Write a schema record (ids chosen by the caller)."""
        self._schemas.append(schema)
        self._record(schema)

    def add_channel(self, channel: Channel) -> None:
        """Write a channel record (ids chosen by the caller)."""
        self._channels.append(channel)
        self._record(channel)

    def copy_chunk(self, data: bytes, index: ChunkIndex, counts: Mapping[int, int]) -> None:
        """Write a chunk record and its message index records verbatim (``data``, as stored).

        Args:
            data: the chunk record followed by its message index records.
            index: the chunk's index in its source file.
            counts: messages per channel id in the chunk.
        """
        start = self._sink.tell()
        shift = start - index.chunk_start_offset
        self._write(data)
        self._chunk_indexes.append(ChunkIndex(
            chunk_start_offset=start, chunk_length=index.chunk_length, compression=index.compression,
            compressed_size=index.compressed_size, message_end_time=index.message_end_time,
            message_index_length=index.message_index_length,
            message_index_offsets={c: o + shift for c, o in index.message_index_offsets.items()},
            message_start_time=index.message_start_time, uncompressed_size=index.uncompressed_size))
        if counts:
            self._span(index.message_start_time, index.message_end_time, counts)

    def write_records(self, records: NDArray[np.uint8], offsets: NDArray[np.int64], channel_id: NDArray[np.uint16],
                      log_time_ns: NDArray[np.int64]) -> None:
        """Write complete message records, contiguous in ``records``, as chunks with message indexes.

        Args:
            records: the message records back to back, uint8.
            offsets: start of each record in ``records``, ascending, (M,).
            channel_id, log_time_ns: each record's channel and log time, (M,).
        """
        if not len(offsets):
            return
        ends = np.append(offsets[1:], len(records))
        cuts = np.searchsorted(ends, np.arange(self._chunk_size, int(ends[-1]), self._chunk_size), side="left") + 1
        bounds = np.unique(np.concatenate([[0], np.minimum(cuts, len(offsets)), [len(offsets)]]))
        for a, b in itertools.pairwise(bounds):
            base = int(offsets[a])
            top = int(ends[b - 1])
            self._chunk(records[base:top], offsets[a:b] - base, channel_id[a:b], log_time_ns[a:b])

    def _chunk(self, records: NDArray[np.uint8], offsets: NDArray[np.int64], channel_id: NDArray[np.uint16],
               log_time_ns: NDArray[np.int64]) -> None:
        raw = records.tobytes()
        data = self._compressor.compress(raw) if self._compressor else raw
        start_ns, end_ns = int(log_time_ns.min()), int(log_time_ns.max())
        head = RecordBuilder()
        head.start_record(Opcode.CHUNK)
        for value in (start_ns, end_ns, len(raw)):
            head.write8(value)
        head.write4(zlib.crc32(raw))
        head.write_prefixed_string(self._compression)
        head.write8(len(data))
        chunk_start = self._sink.tell()
        header = bytearray(head.end())
        header[1:9] = (len(header) - 9 + len(data)).to_bytes(8, "little")
        self._write(bytes(header))
        self._write(data)
        chunk_length = self._sink.tell() - chunk_start
        index_offsets, counts = {}, {}
        for channel in np.unique(channel_id).tolist():
            rows = channel_id == channel
            index_offsets[channel] = self._sink.tell()
            counts[channel] = int(np.count_nonzero(rows))
            self._write(_message_index(channel, log_time_ns[rows], offsets[rows]))
        self._chunk_indexes.append(ChunkIndex(
            chunk_start_offset=chunk_start, chunk_length=chunk_length, compression=self._compression,
            compressed_size=len(data), message_end_time=end_ns, message_index_length=self._sink.tell() - chunk_start
            - chunk_length, message_index_offsets=index_offsets, message_start_time=start_ns,
            uncompressed_size=len(raw)))
        self._span(start_ns, end_ns, counts)

    def add_metadata(self, name: str, values: Mapping[str, str]) -> None:
        """Write a metadata record (e.g. ``rosbag2``'s ``serialized_metadata``) and index it."""
        offset = self._sink.tell()
        self._record(Metadata(name=name, metadata=dict(values)))
        self._metadata.append(MetadataIndex(offset=offset, length=self._sink.tell() - offset, name=name))

    def fsync(self) -> None:
        """Force everything written so far to the storage device."""
        self._sink.fsync()

    # ------------------------------------------------------------------ end
    def finish(self) -> None:
        """Write the data end, summary and footer; fsync and close."""
        builder = RecordBuilder()
        DataEnd(self._crc).write(builder)
        self._write(builder.end())
        summary_start = self._sink.tell()
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []
        statistics = Statistics(
            attachment_count=0, channel_count=len(self._channels), channel_message_counts=dict(self._counts),
            chunk_count=len(self._chunk_indexes), message_count=sum(self._counts.values()),
            message_end_time=self._end_ns, message_start_time=self._start_ns or 0, metadata_count=len(self._metadata),
            schema_count=len(self._schemas))
        groups = [(Opcode.SCHEMA, self._schemas), (Opcode.CHANNEL, self._channels), (Opcode.STATISTICS, [statistics]),
                  (Opcode.CHUNK_INDEX, self._chunk_indexes), (Opcode.METADATA_INDEX, self._metadata)]
        for opcode, records in groups:
            group_start = summary.count
            for record in records:
                record.write(summary)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + group_start,
                                         group_length=summary.count - group_start))
        offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        data = summary.end()
        crc = zlib.crc32(data)
        crc = zlib.crc32(Opcode.FOOTER.to_bytes(1, "little") + (20).to_bytes(8, "little")
                         + summary_start.to_bytes(8, "little") + offset_start.to_bytes(8, "little"), crc)
        footer = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=offset_start, summary_crc=crc).write(footer)
        self._sink.write(data + footer.end() + MCAP_MAGIC)
        self._sink.fsync()
        self._sink.close()

    def abort(self) -> None:
        """Close the file without summary (after an error)."""
        self._sink.close()


def _message_index(channel: int, log_time_ns: NDArray[np.int64], offsets: NDArray[np.int64]) -> bytes:
    pairs = np.empty(len(offsets), _INDEX_PAIR)
    pairs["log_time"], pairs["offset"] = log_time_ns, offsets
    body = pairs.tobytes()
    return (bytes([Opcode.MESSAGE_INDEX]) + (2 + 4 + len(body)).to_bytes(8, "little") + channel.to_bytes(2, "little")
            + len(body).to_bytes(4, "little") + body)
