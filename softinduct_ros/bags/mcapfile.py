"""One crash-safe MCAP file in the rosbag2 ``ros2`` profile (shared by the writer and recovery).

The mcap library's :class:`mcap.writer.Writer` keeps the open chunk in memory and writes a whole
chunk record (plus its message indexes) when the chunk is full or on ``flush()``. Here it writes
into :class:`FileSink`, an unbuffered file that fsyncs on demand, so after :meth:`McapFile.flush`
every message written so far is in complete, CRC-protected chunks on disk: a killed process loses
only the open chunk, and ``recover`` rebuilds the summary from the chunks.
"""

from __future__ import annotations

import os
from collections import defaultdict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from softinduct_ros import __version__
from softinduct_ros.bags.errors import BagWriteError
from softinduct_ros.bags.metadata import FileRecord, TopicRecord, dump_metadata

__all__ = ["DEFAULT_CHUNK_SIZE_BYTES", "FileSink", "McapFile", "write_error"]

#: Uncompressed size at which a chunk is closed even before the next flush.
DEFAULT_CHUNK_SIZE_BYTES = 1 << 20
_LIBRARY = f"softinduct-{__version__}; {LIBRARY_IDENTIFIER}"
_MAX_TIME_NS = (1 << 64) - 1


def write_error(path: Path, err: OSError, action: str) -> BagWriteError:
    """Return a BagWriteError for ``err`` raised while ``action`` on ``path``."""
    msg = (
        f"cannot {action} {path}: {err.strerror or err} (errno {err.errno}); free disk space or "
        "fix the folder permissions; data flushed before this error can be rebuilt with "
        "`softinduct bag recover`"
    )
    return BagWriteError(msg, path=path, error_number=err.errno)


class FileSink:
    """Unbuffered, create-only output file that counts its bytes and fsyncs on demand.

    It has the ``write``/``tell``/``flush`` methods :class:`mcap.writer.Writer` uses; every
    :class:`OSError` becomes a :class:`BagWriteError` naming the file and the errno.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.size_bytes = 0
        try:
            self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except OSError as err:
            raise write_error(path, err, "create") from err

    def write(self, data: bytes | memoryview) -> int:
        """Write all of ``data`` (looping over short writes); return its length."""
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as err:
            raise write_error(self.path, err, "write") from err
        self.size_bytes += len(data)
        return len(data)

    def tell(self) -> int:
        """Return the number of bytes written (the file offset)."""
        return self.size_bytes

    def flush(self) -> None:
        """Nothing is buffered in user space."""

    def fsync(self) -> None:
        """Force the written bytes to the storage device."""
        try:
            os.fsync(self._fd)
        except OSError as err:
            raise write_error(self.path, err, "fsync") from err

    def close(self) -> None:
        """Close the file descriptor (idempotent)."""
        fd, self._fd = self._fd, -1
        if fd >= 0:
            os.close(fd)


class McapFile:
    """One ``.mcap`` file of a bag: ``ros2`` profile, schemas, channels, per-topic statistics.

    Args:
        path: file to create (must not exist).
        compression: zstd-compress chunks.
        chunk_size_bytes: uncompressed size at which a chunk is closed.
    """

    def __init__(self, path: Path, *, compression: bool, chunk_size_bytes: int) -> None:
        self.path = path
        self._sink = FileSink(path)
        self._mcap = Writer(
            self._sink,  # type: ignore[arg-type]
            chunk_size=chunk_size_bytes,
            compression=CompressionType.ZSTD if compression else CompressionType.NONE,
        )
        self._schema_ids: dict[str, int] = {}
        self._channel_ids: dict[str, int] = {}
        self._counts: dict[str, int] = defaultdict(int)
        self._message_count = 0
        self._start_ns = _MAX_TIME_NS
        self._end_ns = 0
        self._mcap.start(profile="ros2", library=_LIBRARY)

    @property
    def size_bytes(self) -> int:
        """Bytes on disk (the open chunk is not counted until it is closed)."""
        return self._sink.size_bytes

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
        schema_id = self._schema_ids.get(topic.msgtype)
        if schema_id is None:
            schema_id = self._mcap.register_schema(
                topic.msgtype, schema_encoding, definition.encode()
            )
            self._schema_ids[topic.msgtype] = schema_id
        metadata = {
            "offered_qos_profiles": topic.offered_qos_profiles,
            "topic_type_hash": topic.type_description_hash,
        }
        self._channel_ids[topic.name] = self._mcap.register_channel(
            topic.name, topic.serialization_format, schema_id, metadata
        )

    def write(
        self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int, sequence: int = 0
    ) -> None:
        """Append one message of a registered ``topic`` to the open chunk."""
        self._mcap.add_message(
            self._channel_ids[topic], log_time_ns, data, publish_time_ns, sequence
        )
        self._counts[topic] += 1
        self._message_count += 1
        self._start_ns = min(self._start_ns, log_time_ns)
        self._end_ns = max(self._end_ns, log_time_ns)

    def flush(self) -> None:
        """Close the open chunk, write it and fsync: everything written so far is on disk."""
        self._mcap.flush()
        self._sink.fsync()

    def finish(self, information: Mapping[str, Any]) -> FileRecord:
        """Write the ``rosbag2`` metadata record, the index and summary, fsync and close.

        Args:
            information: this file's rosbag2 metadata (what ``ros2 bag info file.mcap`` shows).
        """
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_metadata(information)})
        self._mcap.finish()
        self._sink.fsync()
        self._sink.close()
        return self.record()

    def abort(self) -> None:
        """Close the file without index or summary (after a write error)."""
        self._sink.close()
