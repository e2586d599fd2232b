"""Crash-safe rosbag2 MCAP bag writer for serialized (CDR) messages.

Layout, as ``ros2 bag record -s mcap`` writes it::

    bag_dir/
      metadata.yaml              # version 9; rewritten at every split and at close
      <bag_dir.name>_0.mcap      # split files _1, _2, ... (zstd-compressed chunks)

Crash safety: the open chunk is closed, written and fsynced at least every ``flush_interval_s``
(on :meth:`BagWriter.write` when due, and whenever the owner calls :meth:`BagWriter.flush`, e.g.
from a timer), so a SIGKILL loses at most that much data (plus the few ms the file's writer
thread needs to compress and write it: :mod:`softinduct_ros.bags.mcapfile`). The index and
summary are written at :meth:`BagWriter.split` / :meth:`BagWriter.close`; a killed writer leaves
complete chunks without index, which :func:`softinduct_ros.bags.recover.recover_bag` turns back
into an indexed bag. (rosbags' own Writer keeps every chunk's index in memory until close, and the rosbag2 C++ writer
buffers whole chunks as well.)

Split by size works at chunk granularity, as in rosbag2's MCAP plugin: a file is closed before the
next message once its on-disk size reached ``max_bag_size_bytes``; with size splitting the chunk
size is lowered to an eighth of the limit, so a file overshoots by at most about that much.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TypeVar

import yaml
from rosbags.typesys.store import Typestore

from softinduct_ros import __version__
from softinduct_ros.bags.closing import Closing
from softinduct_ros.bags.errors import BagConfigError, BagWriteError
from softinduct_ros.bags.filesink import DEFAULT_CHUNK_SIZE_BYTES, write_error
from softinduct_ros.bags.mcapfile import McapFile
from softinduct_ros.bags.metadata import (
    FileRecord,
    TopicRecord,
    build_metadata,
    write_metadata,
)
from softinduct_ros.bags.typestore import (
    default_typestore,
    message_definition,
    msgtype_name,
    type_hash,
)

__all__ = ["MIN_SPLIT_SIZE_BYTES", "BagWriter", "bag_file_name", "prepare_bag_dir"]

#: Smallest accepted ``max_bag_size_bytes`` (rosbag2's MCAP plugin minimum).
MIN_SPLIT_SIZE_BYTES = 1024
_MIN_CHUNK_SIZE_BYTES = 4096
_T = TypeVar("_T")


def bag_file_name(bag_dir: Path, index: int) -> str:
    """Return rosbag2's name of storage file ``index`` of ``bag_dir``: ``<name>_<index>.mcap``."""
    return f"{bag_dir.name}_{index}.mcap"


def _check_options(
    flush_interval_s: float, max_bag_size_bytes: int, max_bag_duration_s: float
) -> None:
    """Raise BagConfigError for an out-of-range writer option."""
    if not (math.isfinite(flush_interval_s) and flush_interval_s > 0.0):
        msg = f"flush_interval_s = {flush_interval_s!r} must be a finite number > 0 s (e.g. 1.0)"
        raise BagConfigError(msg)
    if max_bag_size_bytes != 0 and max_bag_size_bytes < MIN_SPLIT_SIZE_BYTES:
        msg = (
            f"max_bag_size_bytes = {max_bag_size_bytes} must be 0 (no split by size) or "
            f">= {MIN_SPLIT_SIZE_BYTES}"
        )
        raise BagConfigError(msg)
    if not (math.isfinite(max_bag_duration_s) and max_bag_duration_s >= 0.0):
        msg = (
            f"max_bag_duration_s = {max_bag_duration_s!r} must be 0 (no split) or a finite "
            "number > 0 s"
        )
        raise BagConfigError(msg)


def prepare_bag_dir(bag_dir: Path) -> None:
    """Create ``bag_dir`` (and parents); refuse a non-empty existing folder."""
    try:
        bag_dir.mkdir(parents=True, exist_ok=True)
        if any(bag_dir.iterdir()):
            msg = f"bag folder {bag_dir} exists and is not empty; choose a new bag name"
            raise BagConfigError(msg)
    except OSError as err:
        raise write_error(bag_dir, err, "create bag folder") from err


def _check_qos(offered_qos_profiles: str, topic: str) -> None:
    """Raise BagConfigError unless ``offered_qos_profiles`` is a YAML list (or empty)."""
    try:
        ok = not offered_qos_profiles.strip() or isinstance(
            yaml.safe_load(offered_qos_profiles), list
        )
    except (AttributeError, yaml.YAMLError):
        ok = False
    if not ok:
        msg = (
            f"offered_qos_profiles of {topic} must be a rosbag2 YAML list of QoS profiles "
            f"(or ''), got {offered_qos_profiles!r}"
        )
        raise BagConfigError(msg)


class BagWriter(Closing):
    """Write serialized messages into a rosbag2 MCAP bag folder.

    Not thread-safe: call it from one thread (a single-threaded executor), or hold one lock
    around ``write``/``flush``/``split``/``close`` when callbacks run in parallel.

    Args:
        bag_dir: bag folder to create (must not exist or be empty).
        compression: zstd-compress chunks (rosbag2 ``--storage-preset-profile`` style chunk
            compression; metadata ``compression_mode`` stays '').
        flush_interval_s: longest time in s that written data stays in memory (> 0).
        max_bag_size_bytes: split into a new file once a file reaches this size (0: never;
            else >= 1024).
        max_bag_duration_s: split into a new file once a file spans this log-time duration in s
            (0: never).
        typestore: type store for message definitions and hashes (default: Kilted plus
            ``softinduct_msgs``).

    Raises:
        BagConfigError: an option is out of range or the folder is not empty.
        BagWriteError: the folder or first file cannot be created.
    """

    def __init__(
        self,
        bag_dir: Path,
        *,
        compression: bool = True,
        flush_interval_s: float = 1.0,
        max_bag_size_bytes: int = 0,
        max_bag_duration_s: float = 0.0,
        typestore: Typestore | None = None,
    ) -> None:
        _check_options(flush_interval_s, max_bag_size_bytes, max_bag_duration_s)
        self.path = Path(bag_dir)
        self._compression = compression
        self._flush_interval_s = flush_interval_s
        self._max_size_bytes = max_bag_size_bytes
        self._max_duration_ns = round(max_bag_duration_s * 1e9)
        self._splits = bool(max_bag_size_bytes or self._max_duration_ns)
        self._chunk_size_bytes = (
            min(DEFAULT_CHUNK_SIZE_BYTES, max(_MIN_CHUNK_SIZE_BYTES, max_bag_size_bytes // 8))
            if max_bag_size_bytes
            else DEFAULT_CHUNK_SIZE_BYTES
        )
        self._typestore = typestore or default_typestore()
        self._topics: dict[str, TopicRecord] = {}
        self._definitions: dict[str, str] = {}
        self._done: list[FileRecord] = []
        self._failure: BagWriteError | None = None
        self._closed = False
        prepare_bag_dir(self.path)
        self._file = self._open_file()
        self._next_flush = time.monotonic() + flush_interval_s

    # ------------------------------------------------------------------ properties
    @property
    def topics(self) -> Mapping[str, TopicRecord]:
        """Registered topics by name."""
        return dict(self._topics)

    @property
    def files(self) -> list[Path]:
        """Storage files written so far (finished ones and the open one), in order."""
        names = [r.path for r in self._done] + ([] if self._closed else [self._file.path.name])
        return [self.path / name for name in names]

    @property
    def message_count(self) -> int:
        """Messages written so far (over all files)."""
        done = sum(r.message_count for r in self._done)
        return done + (0 if self._closed else self._file.message_count)

    @property
    def closed(self) -> bool:
        """True once :meth:`close` ran."""
        return self._closed

    @property
    def custom_data(self) -> dict[str, str]:
        """``custom_data`` of ``metadata.yaml``: chunk compression and writer version."""
        return {
            "softinduct.chunk_compression": "zstd" if self._compression else "none",
            "softinduct.writer": f"softinduct {__version__}",
        }

    # ------------------------------------------------------------------ topics
    def add_topic(
        self,
        name: str,
        msgtype: str,
        offered_qos_profiles: str = "",
        serialization_format: str = "cdr",
    ) -> TopicRecord:
        """Register a topic before writing to it (idempotent for an identical registration).

        Args:
            name: fully qualified topic name, e.g. ``/inductance``.
            msgtype: ``pkg/msg/Type`` (or ``pkg/Type``) known to the typestore.
            offered_qos_profiles: the publishers' QoS as rosbag2 YAML (a list of profiles with
                history, depth, reliability, durability, deadline, lifespan, liveliness,
                liveliness_lease_duration, avoid_ros_namespace_conventions), or ''.
            serialization_format: rmw serialization format of the bytes (``cdr``).

        Raises:
            BagConfigError: bad name, unknown type, bad QoS text, or the name is already
                registered with another type.
        """
        self._check_usable()
        topic = self._topic_record(name, msgtype, offered_qos_profiles, serialization_format)
        known = self._topics.get(name)
        if known is not None:
            if known != topic:
                msg = f"topic {name} is already registered as {known.msgtype}; use another name"
                raise BagConfigError(msg)
            return known
        self._definitions.setdefault(
            topic.msgtype, message_definition(topic.msgtype, self._typestore)
        )
        self._topics[name] = topic
        self._guard(lambda: self._file.add_channel(topic, self._definitions[topic.msgtype]))
        return topic

    def _topic_record(
        self, name: str, msgtype: str, offered_qos_profiles: str, serialization_format: str
    ) -> TopicRecord:
        if not (isinstance(name, str) and name.startswith("/") and len(name) > 1):
            msg = f"topic name {name!r} must be fully qualified, e.g. '/inductance'"
            raise BagConfigError(msg)
        if not serialization_format:
            msg = f"serialization_format of {name} must not be empty (use 'cdr')"
            raise BagConfigError(msg)
        _check_qos(offered_qos_profiles, name)
        normalized = msgtype_name(msgtype)
        return TopicRecord(
            name,
            normalized,
            serialization_format,
            offered_qos_profiles,
            type_hash(normalized, self._typestore),
        )

    # ------------------------------------------------------------------ writing
    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one serialized message; flush and split when due.

        Args:
            topic: a registered topic name.
            data: the serialized message (CDR bytes as ``raw=True`` subscriptions deliver).
            log_time_ns: receive time in ns since the epoch (>= 0); also used as publish time.

        Raises:
            BagConfigError: unregistered topic or negative time.
            BagWriteError: the disk refused the data (the writer is unusable afterwards).
        """
        if self._closed or self._failure is not None:
            self._check_usable()
        if topic not in self._topics:
            msg = f"topic {topic!r} is not registered; call add_topic({topic!r}, msgtype) first"
            raise BagConfigError(msg)
        if log_time_ns < 0:
            msg = f"log_time_ns = {log_time_ns} of {topic} must be >= 0 (ns since the epoch)"
            raise BagConfigError(msg)
        if self._splits and self._file.message_count and self._split_due(log_time_ns):
            self.split()
        try:
            self._file.write(topic, data, log_time_ns, log_time_ns)
        except BagWriteError as err:
            self._failure = err
            raise
        if time.monotonic() >= self._next_flush:
            self.flush(wait=False)

    def _split_due(self, log_time_ns: int) -> bool:
        by_size = self._max_size_bytes and self._file.size_bytes >= self._max_size_bytes
        by_time = (
            self._max_duration_ns and log_time_ns - self._file.start_ns >= self._max_duration_ns
        )
        return bool(by_size or by_time)

    def flush(self, *, wait: bool = True) -> None:
        """Close the open chunk, write it and fsync (a no-op for an empty chunk but the fsync).

        Args:
            wait: return once it is on disk; else leave the writing to the file's writer thread
                (a disk error is then raised by a later call).

        Raises:
            BagWriteError: the disk refused the data.
        """
        self._check_usable()
        self._guard(lambda: self._file.flush(wait=wait))
        self._next_flush = time.monotonic() + self._flush_interval_s

    def split(self) -> Path:
        """Finish the current file (index, summary, ``metadata.yaml``) and start the next one.

        Returns:
            The new file's path.
        """
        self._check_usable()
        self._finish_file()
        self._file = self._open_file()
        for topic in self._topics.values():
            self._guard(lambda t=topic: self._file.add_channel(t, self._definitions[t.msgtype]))
        return self._file.path

    def close(self) -> None:
        """Finish the current file and write ``metadata.yaml`` (idempotent).

        After a :class:`BagWriteError` the open file is only closed (no index: recover it).
        """
        if self._closed:
            return
        self._closed = True
        if self._failure is not None:
            self._file.abort()
            return
        self._finish_file()

    # ------------------------------------------------------------------ internals
    def _open_file(self) -> McapFile:
        path = self.path / bag_file_name(self.path, len(self._done))
        return self._guard(
            lambda: McapFile(
                path, compression=self._compression, chunk_size_bytes=self._chunk_size_bytes
            )
        )

    def _finish_file(self) -> None:
        info = build_metadata(list(self._topics.values()), [self._file.record()], self.custom_data)
        self._done.append(self._guard(lambda: self._file.finish(info)))
        bag_info = build_metadata(list(self._topics.values()), self._done, self.custom_data)
        self._guard(lambda: write_metadata(self.path, bag_info))

    def _guard(self, action: Callable[[], _T]) -> _T:
        """Run ``action()``; remember a BagWriteError so later calls fail fast, and re-raise it."""
        try:
            return action()
        except BagWriteError as err:
            self._failure = err
            raise

    def _check_usable(self) -> None:
        if self._closed:
            msg = f"bag {self.path} is closed; open a new BagWriter"
            raise BagConfigError(msg)
        if self._failure is not None:
            msg = f"bag {self.path} stopped after a write error: {self._failure}"
            raise BagWriteError(
                msg, path=Path(self._failure.filename), error_number=self._failure.errno
            )
