"""Read rosbag2 MCAP bags (a bag folder or a bare ``.mcap``) in log-time order.

Every failure of the input (missing, not MCAP, truncated, no index, bad CRC, undecodable message)
becomes one :class:`BagReadError` naming the file, never an exception from the mcap internals.
A bag whose recorder was killed has no index: the error says to run ``softinduct bag recover``.

Typical use::

    with BagReader(path) as bag:
        for message in bag.messages(["/inductance"]):
            scan = bag.deserialize(message)

    arrays = read_topic_arrays(path, "/inductance", ["inductance_h", "sequence"])
    arrays.log_time_ns, arrays.stamp_ns, arrays.values["inductance_h"]   # (N,), (N,), (N, C)
"""

from __future__ import annotations

import heapq
import re
import struct
from collections.abc import Iterable, Iterator, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import IO, Any, NamedTuple

import numpy as np
import zstandard
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.summary import Summary
from rosbags.typesys.store import Typestore

from softinduct_ros.bags.closing import Closing
from softinduct_ros.bags.errors import BagConfigError, BagReadError
from softinduct_ros.bags.metadata import read_metadata
from softinduct_ros.bags.typestore import build_typestore

__all__ = [
    "BagFile",
    "BagMessage",
    "BagReader",
    "TopicArrays",
    "TopicInfo",
    "bag_files",
    "read_topic_arrays",
]

#: Everything the mcap library, zstandard and the OS raise on a bad input file.
MCAP_ERRORS: tuple[type[BaseException], ...] = (
    McapError,
    OSError,
    EOFError,
    ValueError,
    KeyError,
    IndexError,
    struct.error,
    zstandard.ZstdError,
)
_SPLIT_INDEX = re.compile(r"_(\d+)\.mcap$")


class BagMessage(NamedTuple):
    """One serialized message as stored: topic, type, receive time (ns) and CDR bytes."""

    topic: str
    msgtype: str
    log_time_ns: int
    data: bytes


class TopicInfo(NamedTuple):
    """A topic of a bag, merged over its files."""

    name: str
    msgtype: str
    message_count: int
    serialization_format: str
    offered_qos_profiles: str
    type_description_hash: str
    definition: str


class BagFile(NamedTuple):
    """One storage file: size, counts, time span (ns) and chunk compression(s)."""

    path: Path
    size_bytes: int
    message_count: int
    start_ns: int
    end_ns: int
    chunk_count: int
    compression: str


class TopicArrays(NamedTuple):
    """Fields of every message of one topic as arrays (row i = message i in log-time order).

    Attributes:
        log_time_ns: receive times, int64 ns, shape (N,).
        stamp_ns: ``header.stamp`` in int64 ns, shape (N,); None if the type has no header.
        values: field path -> array of shape (N,) for scalars or (N, K) for arrays.
    """

    log_time_ns: np.ndarray
    stamp_ns: np.ndarray | None
    values: dict[str, np.ndarray]


def read_error(path: Path, err: BaseException, doing: str = "read") -> BagReadError:
    """Return the one-line BagReadError for ``err`` raised while reading ``path``."""
    detail = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    return BagReadError(f"cannot {doing} {path}: {detail} (corrupted or not an MCAP bag file?)")


def _split_order(path: Path) -> tuple[int, str]:
    match = _SPLIT_INDEX.search(path.name)
    return (int(match.group(1)) if match else -1, path.name)


def bag_files(bag: Path, *, use_metadata: bool = True) -> list[Path]:
    """Return the storage files of ``bag`` (a folder or one ``.mcap``) in split order.

    With ``use_metadata``, the folder's ``metadata.yaml`` decides when present; otherwise every
    ``*.mcap`` in the folder, ordered by the ``_<index>`` suffix.

    Raises:
        BagReadError: missing path, no ``.mcap`` file, or a listed file is missing.
    """
    if bag.is_file():
        return [bag]
    if not bag.is_dir():
        raise BagReadError(f"bag {bag} does not exist (give a bag folder or an .mcap file)")
    metadata = read_metadata(bag) if use_metadata else None
    if metadata is None:
        files = sorted(bag.glob("*.mcap"), key=_split_order)
    else:
        files = [bag / Path(str(name)).name for name in metadata.get("relative_file_paths", [])]
        if missing := [str(p) for p in files if not p.is_file()]:
            raise BagReadError(f"bag {bag}: files listed in metadata.yaml are missing: {missing}")
    if not files:
        raise BagReadError(f"{bag} holds no .mcap file; not a rosbag2 MCAP bag folder")
    return files


def _open_summary(path: Path, stream: IO[bytes], bag: Path) -> tuple[SeekingReader, Summary]:
    """Return the reader and summary of one file, BagReadError if it has no index."""
    try:
        reader = SeekingReader(stream, validate_crcs=True)
    except MCAP_ERRORS as err:
        raise BagReadError(f"{path} is not an MCAP file ({type(err).__name__}: {err})") from err
    try:
        summary = reader.get_summary()
    except MCAP_ERRORS:
        summary = None
    if summary is None or summary.statistics is None:
        msg = (
            f"{path} has no valid index/summary (recorder killed or file truncated?); run "
            f"`softinduct bag recover {bag}` to rebuild it"
        )
        raise BagReadError(msg)
    return reader, summary


class _OpenFile(NamedTuple):
    path: Path
    reader: SeekingReader
    summary: Summary


def _file_stats(entry: _OpenFile) -> BagFile:
    stats = entry.summary.statistics
    assert stats is not None  # checked by _open_summary
    compressions = sorted({c.compression or "none" for c in entry.summary.chunk_indexes})
    return BagFile(
        path=entry.path,
        size_bytes=entry.path.stat().st_size,
        message_count=stats.message_count,
        start_ns=stats.message_start_time,
        end_ns=stats.message_end_time,
        chunk_count=stats.chunk_count,
        compression=",".join(compressions) or "none",
    )


def _merge_topic(known: TopicInfo | None, entry: _OpenFile, channel_id: int) -> TopicInfo:
    """Return the topic of ``channel_id`` with this file's count added to ``known``'s."""
    channel = entry.summary.channels[channel_id]
    schema = entry.summary.schemas.get(channel.schema_id)
    stats = entry.summary.statistics
    count = stats.channel_message_counts.get(channel_id, 0) if stats else 0
    if known is not None:
        return known._replace(message_count=known.message_count + count)
    return TopicInfo(
        name=channel.topic,
        msgtype=schema.name if schema else "",
        message_count=count,
        serialization_format=channel.message_encoding,
        offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
        type_description_hash=channel.metadata.get("topic_type_hash", ""),
        definition=schema.data.decode("utf-8", "replace") if schema else "",
    )


class BagReader(Closing):
    """An open bag: its files, topics and messages in log-time order.

    Args:
        bag: a bag folder or one ``.mcap`` file.
        typestore: store for :meth:`deserialize`; default Kilted + ``softinduct_msgs`` + the
            types defined by the bag's own schemas.

    Raises:
        BagReadError: the bag is missing, truncated, corrupted, not indexed or not MCAP.
    """

    def __init__(self, bag: Path | str, *, typestore: Typestore | None = None) -> None:
        self.path = Path(bag)
        self._typestore = typestore
        self._stack = ExitStack()
        try:
            self.metadata = read_metadata(self.path) if self.path.is_dir() else None
            self._open = [self._open_file(path) for path in bag_files(self.path)]
        except BaseException:
            self._stack.close()
            raise
        self.files = [_file_stats(entry) for entry in self._open]
        self.topics = self._collect_topics()

    def _open_file(self, path: Path) -> _OpenFile:
        try:
            stream = self._stack.enter_context(path.open("rb"))
        except OSError as err:
            raise read_error(path, err, "open") from err
        return _OpenFile(path, *_open_summary(path, stream, self.path))

    def _collect_topics(self) -> dict[str, TopicInfo]:
        topics: dict[str, TopicInfo] = {}
        for entry in self._open:
            for channel_id in sorted(entry.summary.channels):
                name = entry.summary.channels[channel_id].topic
                topics[name] = _merge_topic(topics.get(name), entry, channel_id)
        return topics

    # ------------------------------------------------------------------ summary values
    @property
    def summaries(self) -> list[Summary]:
        """The mcap summary (schemas, channels, statistics, chunk indexes) of each file, in file order."""
        return [entry.summary for entry in self._open]

    @property
    def message_count(self) -> int:
        """Messages in all files."""
        return sum(f.message_count for f in self.files)

    @property
    def start_ns(self) -> int:
        """Earliest log time in ns (0 for an empty bag)."""
        used = [f.start_ns for f in self.files if f.message_count]
        return min(used, default=0)

    @property
    def end_ns(self) -> int:
        """Latest log time in ns (0 for an empty bag)."""
        return max((f.end_ns for f in self.files if f.message_count), default=0)

    # ------------------------------------------------------------------ messages
    def messages(
        self,
        topics: Iterable[str] | None = None,
        *,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Yield messages in log-time order over all files.

        Args:
            topics: topic names to keep (default: all).
            start_ns: keep messages with log time >= this (ns).
            end_ns: keep messages with log time < this (ns).

        Raises:
            BagConfigError: a requested topic is not in the bag.
            BagReadError: a chunk is corrupted.
        """
        wanted = self._check_topics(topics)
        streams = [self._file_messages(entry, wanted, start_ns, end_ns) for entry in self._open]
        return heapq.merge(*streams, key=lambda m: m.log_time_ns)

    def _check_topics(self, topics: Iterable[str] | None) -> list[str] | None:
        if topics is None:
            return None
        wanted = [topics] if isinstance(topics, str) else list(topics)
        if unknown := [t for t in wanted if t not in self.topics]:
            msg = f"topics {unknown} are not in bag {self.path} (it has {sorted(self.topics)})"
            raise BagConfigError(msg)
        return wanted

    @staticmethod
    def _file_messages(
        entry: _OpenFile, topics: list[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[BagMessage]:
        try:
            for schema, channel, message in entry.reader.iter_messages(
                topics, log_time_order=True, starting_at=start_ns, ending_before=end_ns
            ):
                name = schema.name if schema else ""
                yield BagMessage(channel.topic, name, message.log_time, message.data)
        except MCAP_ERRORS as err:
            raise read_error(entry.path, err) from err

    @property
    def typestore(self) -> Typestore:
        """The store used by :meth:`deserialize` (built on first use)."""
        if self._typestore is None:
            definitions = {t.msgtype: t.definition for t in self.topics.values() if t.definition}
            self._typestore = build_typestore(extra_definitions=definitions)
        return self._typestore

    def deserialize(self, message: BagMessage) -> Any:
        """Return the message object of ``message`` (rosbags dataclass, numpy arrays inside).

        Raises:
            BagReadError: the bytes do not decode as the topic's type.
        """
        try:
            return self.typestore.deserialize_cdr(message.data, message.msgtype)
        except Exception as err:  # rosbags raises assorted errors for bad bytes
            msg = (
                f"{self.path}: message on {message.topic} at {message.log_time_ns} ns does not "
                f"decode as {message.msgtype}: {type(err).__name__}: {err}"
            )
            raise BagReadError(msg) from err

    def decoded(
        self, topics: Iterable[str] | None = None, **time_range: int | None
    ) -> Iterator[tuple[BagMessage, Any]]:
        """Yield ``(message, deserialized object)`` pairs; arguments as :meth:`messages`."""
        for message in self.messages(topics, **time_range):
            yield message, self.deserialize(message)

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Close the files (idempotent)."""
        self._stack.close()


def _field(obj: Any, path: str) -> Any:
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _stack_column(path: str, column: list[Any], topic: str) -> np.ndarray:
    """Return one field's values over the messages as a (N,) or (N, K) array."""
    if not column or np.isscalar(column[0]) or isinstance(column[0], str):
        return np.asarray(column)
    lengths = {len(value) for value in column}
    if len(lengths) > 1:
        msg = (
            f"field {path} of {topic} has varying lengths {sorted(lengths)} across messages; "
            "read it message by message with BagReader.decoded()"
        )
        raise BagReadError(msg)
    return np.stack([np.asarray(value) for value in column])


def _stamps_ns(objects: Sequence[Any]) -> np.ndarray | None:
    """Return ``header.stamp`` of every object in int64 ns; None if the type has no header."""
    if not objects:
        return np.zeros(0, np.int64)
    if not hasattr(objects[0], "header"):
        return None
    sec = np.fromiter((o.header.stamp.sec for o in objects), np.int64, len(objects))
    nanosec = np.fromiter((o.header.stamp.nanosec for o in objects), np.int64, len(objects))
    return sec * 1_000_000_000 + nanosec


def read_topic_arrays(
    bag: Path | str, topic: str, fields: Sequence[str], *, typestore: Typestore | None = None
) -> TopicArrays:
    """Return ``fields`` (dotted paths, e.g. ``inductance_h``, ``header.stamp.sec``) of ``topic``.

    Raises:
        BagConfigError: the topic is not in the bag or a field does not exist.
        BagReadError: unreadable bag, or an array field changes length between messages.
    """
    with BagReader(bag, typestore=typestore) as reader:
        pairs = list(reader.decoded([topic]))
    objects = [obj for _, obj in pairs]
    try:
        columns = {path: [_field(obj, path) for obj in objects] for path in fields}
    except AttributeError as err:
        names = sorted(getattr(objects[0], "__dataclass_fields__", {}))
        msg = f"{topic} messages have no field {err.name!r} (fields: {names}); fix the field path"
        raise BagConfigError(msg) from err
    return TopicArrays(
        log_time_ns=np.fromiter((m.log_time_ns for m, _ in pairs), np.int64, len(pairs)),
        stamp_ns=_stamps_ns(objects),
        values={path: _stack_column(path, column, topic) for path, column in columns.items()},
    )
