"""One crash-safe MCAP file in the rosbag2 ``ros2`` profile (shared by the writer and recovery).

Messages are appended as complete MCAP message records to one in-memory buffer (a packed header
and the CDR bytes, about 1 us per message). When the buffer reaches ``chunk_size_bytes`` or on
:meth:`McapFile.flush`, the buffer is handed to the file's writer thread, which writes it as a
chunk with its message indexes through
:class:`~softinduct_ros.bags.chunkwriter.ChunkFileWriter` (numpy indexes; zstd, the file write
and the fsync release the GIL), in order, so the caller's thread (in a composed graph: the
control loop's) does not wait the ~3 ms a flush of one second at 1 kHz takes, as rosbag2's
cache consumer thread spares its recorder. ``flush(wait=True)`` returns once everything is on
disk. After a flush every message written before it is, a few ms later, in complete,
CRC-protected chunks on disk: a killed process loses the open chunk and what the thread had not
written yet, and ``recover`` rebuilds the summary from the chunks. A disk error in the thread is
raised by the next call. (The mcap library's Writer, used here before, cost ~4 us per message
and ~3.5 ms of Python per flush of 6,000 messages for the message indexes.)
"""

from __future__ import annotations

import struct
from array import array
from collections import defaultdict, deque
from collections.abc import Callable, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from mcap.opcode import Opcode
from mcap.records import Channel, Schema

from softinduct_ros.bags.chunkwriter import ChunkFileWriter
from softinduct_ros.bags.metadata import FileRecord, TopicRecord, dump_metadata

__all__ = ["McapFile"]

_MAX_TIME_NS = (1 << 64) - 1
#: A message record's opcode, record length, channel id, sequence, log and publish time.
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS_BYTES = _MESSAGE_HEAD.size - 9
#: Chunk writes and fsyncs queued on the writer thread before the caller waits (bounds the memory).
_MAX_PENDING_CHUNKS = 4


class McapFile:
    """One ``.mcap`` file of a bag: ``ros2`` profile, schemas, channels, per-topic statistics.

    Args:
        path: file to create (must not exist).
        compression: zstd-compress chunks.
        chunk_size_bytes: uncompressed size at which a chunk is closed.
    """

    def __init__(self, path: Path, *, compression: bool, chunk_size_bytes: int) -> None:
        self.path = path
        self._file = ChunkFileWriter(path, compression="zstd" if compression else "",
                                     chunk_size_bytes=chunk_size_bytes)
        self._chunk_size_bytes = chunk_size_bytes
        self._schema_ids: dict[str, int] = {}
        self._channel_ids: dict[str, int] = {}
        self._counts: dict[str, int] = defaultdict(int)
        self._message_count = 0
        self._start_ns = _MAX_TIME_NS
        self._end_ns = 0
        self._thread = ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"mcap {path.name}")
        self._pending: deque[Future[None]] = deque()
        self._thread_failed = False
        self._open_chunk()

    def _open_chunk(self) -> None:
        self._records = bytearray()
        self._offsets = array("q")
        self._record_channels = array("H")
        self._log_times = array("q")

    @property
    def size_bytes(self) -> int:
        """Bytes on disk (the open chunk is not counted until it is closed).

        Waits for the chunks queued on the writer thread (their compressed size is only known once
        written), so a writer that splits by size writes its chunks in effect synchronously.
        """
        self._wait()
        return self._file.size_bytes

    @property
    def message_count(self) -> int:
        """Messages written to this file."""
        return self._message_count

    @property
    def start_ns(self) -> int:
        """Earliest log time written, in ns (2^64 - 1 while empty)."""
        return self._start_ns

    def record(self) -> FileRecord:
        """Return the file's statistics."""
        empty = not self.message_count
        return FileRecord(
            path=self.path.name,
            start_ns=0 if empty else self._start_ns,
            end_ns=self._end_ns,
            topic_counts={t: self._counts.get(t, 0) for t in self._channel_ids},
        )

    def add_channel(
        self, topic: TopicRecord, definition: str, schema_encoding: str = "ros2msg"
    ) -> None:
        """Register ``topic`` (and its type's schema, once per type) in the file."""
        self._wait()
        schema_id = self._schema_ids.get(topic.msgtype)
        if schema_id is None:
            schema_id = len(self._schema_ids) + 1
            self._file.add_schema(Schema(id=schema_id, name=topic.msgtype, encoding=schema_encoding,
                                         data=definition.encode()))
            self._schema_ids[topic.msgtype] = schema_id
        metadata = {
            "offered_qos_profiles": topic.offered_qos_profiles,
            "topic_type_hash": topic.type_description_hash,
        }
        channel_id = len(self._channel_ids) + 1
        self._file.add_channel(Channel(id=channel_id, schema_id=schema_id, topic=topic.name,
                                       message_encoding=topic.serialization_format, metadata=metadata))
        self._channel_ids[topic.name] = channel_id

    def write(
        self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int, sequence: int = 0
    ) -> None:
        """Append one message of a registered ``topic`` to the open chunk."""
        channel_id = self._channel_ids[topic]
        records = self._records
        self._offsets.append(len(records))
        self._record_channels.append(channel_id)
        self._log_times.append(log_time_ns)
        records += _MESSAGE_HEAD.pack(Opcode.MESSAGE, _MESSAGE_FIELDS_BYTES + len(data), channel_id, sequence,
                                      log_time_ns, publish_time_ns)
        records += data
        self._counts[topic] += 1
        self._message_count += 1
        self._start_ns = min(self._start_ns, log_time_ns)
        self._end_ns = max(self._end_ns, log_time_ns)
        if len(records) >= self._chunk_size_bytes:
            self._close_chunk()

    def _close_chunk(self) -> None:
        """Hand the open chunk (if any message is in it) to the writer thread."""
        if self._offsets:
            self._submit(self._file.write_records, np.frombuffer(self._records, np.uint8),
                         np.frombuffer(self._offsets, np.int64), np.frombuffer(self._record_channels, np.uint16),
                         np.frombuffer(self._log_times, np.int64))
            self._open_chunk()

    def _submit(self, action: Callable[..., None], *args: Any) -> None:
        """Queue ``action(*args)`` on the writer thread; raise an earlier failure of it first."""
        while self._pending and (self._pending[0].done() or len(self._pending) >= _MAX_PENDING_CHUNKS):
            self._pending.popleft().result()
        self._pending.append(self._thread.submit(self._in_thread, action, *args))

    def _in_thread(self, action: Callable[..., None], *args: Any) -> None:
        """Run ``action(*args)`` on the writer thread; after a failure write nothing more."""
        if self._thread_failed:
            return
        try:
            action(*args)
        except BaseException:
            self._thread_failed = True
            raise

    def _wait(self) -> None:
        """Return once the writer thread has done everything queued (raising its error, if any)."""
        while self._pending:
            self._pending.popleft().result()

    def flush(self, *, wait: bool = True) -> None:
        """Close the open chunk and have it written and fsynced.

        Args:
            wait: return only once everything written so far is on disk; else return at once
                (the writer thread writes and fsyncs in order).
        """
        self._close_chunk()
        self._submit(self._file.fsync)
        if wait:
            self._wait()

    def finish(self, information: Mapping[str, Any]) -> FileRecord:
        """Write the ``rosbag2`` metadata record, the index and summary, fsync and close.

        Args:
            information: this file's rosbag2 metadata (what ``ros2 bag info file.mcap`` shows).
        """
        self._close_chunk()
        try:
            self._wait()
        finally:
            self._thread.shutdown()
        self._file.add_metadata("rosbag2", {"serialized_metadata": dump_metadata(information)})
        self._file.finish()
        return self.record()

    def abort(self) -> None:
        """Close the file without index or summary (after a write error)."""
        self._thread.shutdown(cancel_futures=True)
        self._pending.clear()
        self._file.abort()
