"""Re-run calibration and joint estimation over a recorded bag with new parameters (no DDS).

What the ``calibration`` and ``joint_estimator`` nodes compute live is recomputed from the
bag's ``/inductance`` scans (and ``/pressures`` for the revolute joint's compliance compensation)
with the same pure core: :func:`~softinduct_ros.estimation.lengths.lengths_from_scan` (Eq 4.2)
and :class:`~softinduct_ros.estimation.joint.JointEstimator` (Eqs 5.1-5.5, 5.10, 5.11, 6.2). The
output bag holds every original message unchanged plus the recomputed topics under a prefix::

    <prefix>/actuator_lengths   softinduct_msgs/msg/ActuatorLengthArray
    <prefix>/joint_estimate     softinduct_msgs/msg/JointEstimate
    <prefix>/joint_states       sensor_msgs/msg/JointState

Each recomputed message carries the header (stamp, frame) of the scan it was computed from and
that scan's log time, as the nodes do. Pressures are used as the node uses them: the latest
``/pressures`` message by log time, and only while it is at most ``pressure_timeout_s`` older than
the scan (log time against log time; live, the node compares its own receive times).

The bag is processed in blocks of about :data:`BLOCK_MESSAGES` messages in log-time order
(:func:`~softinduct_ros.bags.chunks.iter_blocks`, bounded memory), with numpy throughout:

- the input's chunks are copied verbatim (same channel ids, same compression) when every file
  agrees on its schema and channel ids; otherwise their message records are rewritten with new ids;
- the scans and pressures of a block are decoded as matrices when they share one byte layout
  (:mod:`softinduct_ros.bags.cdrblock`), else message by message (:mod:`softinduct_ros.bags.cdr`);
- Eq 4.2 and its validity rules are evaluated on columns; the estimator state (input filter,
  rate window, fault monitor) is carried from block to block, vectorised where
  :func:`~softinduct_ros.estimation.batch.batch_reason` allows, else ``JointEstimator.step`` per
  scan (:mod:`softinduct_ros.estimation.batch`);
- the recomputed messages are encoded from a template of the first scan's and written as new
  chunks (:class:`~softinduct_ros.bags.chunkwriter.ChunkFileWriter`), which overlap the copied
  ones in log time (MCAP allows it; the ``mcap`` library and rosbags merge them by log time).
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
from mcap.records import Channel, Schema
from numpy.typing import NDArray
from rosbags.typesys.store import Typestore

from softinduct_ros import __version__
from softinduct_ros.bags import cdr
from softinduct_ros.bags.cdrblock import OutputRecords, ScanRows, decode_pressure_rows, decode_scan_rows
from softinduct_ros.bags.chunks import MESSAGE_HEADER_BYTES, Block, gather_rows, iter_blocks
from softinduct_ros.bags.chunkwriter import ChunkFileWriter
from softinduct_ros.bags.errors import BagConfigError
from softinduct_ros.bags.metadata import FileRecord, TopicRecord, build_metadata, dump_metadata, write_metadata
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.typestore import message_definition, type_hash
from softinduct_ros.bags.writer import bag_file_name, prepare_bag_dir
from softinduct_ros.control.freshness import FreshnessConfig
from softinduct_ros.estimation.batch import block_estimator
from softinduct_ros.estimation.joint import InputPicker, JointEstimatorConfig, JointMode
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan

__all__ = [
    "BLOCK_MESSAGES",
    "DEFAULT_PREFIX",
    "OUTPUT_TYPES",
    "Progress",
    "ReprocessConfig",
    "ReprocessReport",
    "reprocess_bag",
]

#: Where the recomputed topics go by default.
DEFAULT_PREFIX = "/reprocessed"
#: Recomputed topic (relative to the prefix) -> message type, as the nodes publish them.
OUTPUT_TYPES: dict[str, str] = {
    "actuator_lengths": cdr.ACTUATOR_LENGTHS_TYPE,
    "joint_estimate": cdr.JOINT_ESTIMATE_TYPE,
    "joint_states": cdr.JOINT_STATE_TYPE,
}
#: ``progress(messages_done, messages_total)``, called after every block and at the end.
Progress = Callable[[int, int], None]
#: Messages per block (memory: about 1 kB per message).
BLOCK_MESSAGES = 100_000
_LENGTH_MODES = (JointMode.REVOLUTE, JointMode.CONTINUUM)


@dataclass(frozen=True)
class ReprocessConfig:
    """What to recompute and where to put it.

    Attributes:
        calibration: the ``calibration`` node's lengths (``LengthCalibration.from_parameters``).
        estimator: the ``joint_estimator`` node's pipeline (``config_from_parameters``).
        joint_names: ``JointState.name`` / ``JointEstimate.joint_names`` (the node's
            ``joint_names``, or its default by mode).
        pressure_timeout_s: revolute: a ``/pressures`` message older than this is not used (s).
        prefix: namespace of the recomputed topics, e.g. ``/reprocessed``.
        inductance_topic, pressures_topic: the recorded input topics.
        freshness: the calibration node's stamp check (``max_stamp_age_s``, ``max_future_stamp_s``),
            judged against the scan's log time instead of the node clock; a rejected scan gives
            no recomputed messages, as the node publishes none. None: every scan is used.
    """

    calibration: LengthCalibration
    estimator: JointEstimatorConfig
    joint_names: tuple[str, ...] = ("position",)
    pressure_timeout_s: float = 0.5
    prefix: str = DEFAULT_PREFIX
    inductance_topic: str = "/inductance"
    pressures_topic: str = "/pressures"
    freshness: FreshnessConfig | None = None
    output_topics: dict[str, str] = field(init=False, compare=False)

    def __post_init__(self) -> None:
        prefix = self.prefix.rstrip("/")
        if not (self.prefix.startswith("/") and len(prefix) > 1 and " " not in prefix and "//" not in prefix):
            raise BagConfigError(f"prefix {self.prefix!r} must be a topic namespace such as '/reprocessed'")
        if len(self.joint_names) != self.estimator.joint_count:
            raise BagConfigError(f"joint_names needs {self.estimator.joint_count} name(s) in "
                                 f"{self.estimator.mode.value} mode, got {list(self.joint_names)}")
        if not (math.isfinite(self.pressure_timeout_s) and self.pressure_timeout_s > 0.0):
            raise BagConfigError(f"pressure_timeout_s = {self.pressure_timeout_s} must be a finite number > 0 s")
        topics = {f"{prefix}/{name}": msgtype for name, msgtype in OUTPUT_TYPES.items()}
        object.__setattr__(self, "output_topics", topics)


class ReprocessReport(NamedTuple):
    """What :func:`reprocess_bag` wrote.

    Attributes:
        output: the new bag folder.
        copied: original topic -> messages copied (all of them).
        written: recomputed topic -> messages written (one per scan each).
        scans: ``/inductance`` scans processed.
        rejected_scans: scans refused by the stamp check (no recomputed messages).
        invalid_estimates: scans whose joint estimate has an invalid component.
        pressures_used: whether the bag had the pressures topic.
        elapsed_s: wall time of the whole run (s).
    """

    output: Path
    copied: dict[str, int]
    written: dict[str, int]
    scans: int
    rejected_scans: int
    invalid_estimates: int
    pressures_used: bool
    elapsed_s: float


class _Layout(NamedTuple):
    """Output channels: input (file, channel id) -> output channel id, and the recomputed topics' ids."""

    schemas: list[Schema]
    channels: list[Channel]
    remap: NDArray[np.int64] | None  # (files, 65536) -> output channel id; None: the ids are the input's
    topic_of: NDArray[np.int64]  # (files, 65536) -> index into the input topic names (-1: none)
    outputs: list[int]  # channel ids of OUTPUT_TYPES' topics


def _output_schema(msgtype: str, schema_id: int, typestore: Typestore) -> Schema:
    return Schema(id=schema_id, name=msgtype, encoding="ros2msg", data=message_definition(msgtype, typestore).encode())


def _layout(reader: BagReader, config: ReprocessConfig) -> _Layout:
    """Keep the input's schema and channel ids when every file agrees on them (chunks are then
    copied verbatim), else number the input topics afresh (chunks are rewritten)."""
    summaries = reader.summaries
    names = list(reader.topics)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    consistent = True
    topic_of = np.full((len(summaries), 1 << 16), -1, np.int64)
    for f, summary in enumerate(summaries):
        for sid, schema in summary.schemas.items():
            consistent &= schemas.setdefault(sid, schema) == schema
        for cid, channel in summary.channels.items():
            consistent &= channels.setdefault(cid, channel) == channel
            topic_of[f, cid] = names.index(channel.topic)
    consistent &= len({c.topic for c in channels.values()}) == len(channels)
    remap = None
    if not consistent:
        schemas, channels = _renumbered(reader, topic_of)
        remap = np.where(topic_of >= 0, topic_of + 1, 0)
    out_schemas, out_channels = list(schemas.values()), list(channels.values())
    next_schema, next_channel = max(schemas, default=0) + 1, max(channels, default=-1) + 1
    by_type = {(s.name, s.encoding, s.data): s.id for s in out_schemas}
    outputs = []
    for k, (topic, msgtype) in enumerate(config.output_topics.items()):
        schema = _output_schema(msgtype, next_schema, reader.typestore)
        sid = by_type.get((schema.name, schema.encoding, schema.data))
        if sid is None:
            out_schemas.append(schema)
            sid = by_type[(schema.name, schema.encoding, schema.data)] = next_schema
            next_schema += 1
        metadata = {"offered_qos_profiles": "", "topic_type_hash": type_hash(msgtype, reader.typestore)}
        out_channels.append(Channel(id=next_channel + k, topic=topic, message_encoding="cdr", schema_id=sid,
                                    metadata=metadata))
        outputs.append(next_channel + k)
    return _Layout(out_schemas, out_channels, remap, topic_of, outputs)


def _renumbered(reader: BagReader, topic_of: NDArray[np.int64]) -> tuple[dict[int, Schema], dict[int, Channel]]:
    """Schemas by type (1, 2, ...) and channels by topic (1, 2, ... in the bag's topic order)."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    ids: dict[str, int] = {}
    for f, summary in enumerate(reader.summaries):
        for channel in summary.channels.values():
            cid = int(topic_of[f, channel.id]) + 1
            if cid in channels:
                continue
            old = summary.schemas.get(channel.schema_id)
            sid = 0
            if old is not None:
                sid = ids.setdefault(old.name, len(ids) + 1)
                schemas.setdefault(sid, Schema(id=sid, name=old.name, encoding=old.encoding, data=old.data))
            channels[cid] = Channel(id=cid, topic=channel.topic, message_encoding=channel.message_encoding,
                                    schema_id=sid, metadata=channel.metadata)
    return schemas, channels


class _Scans(NamedTuple):
    """The pipeline's inputs of N scans (row i = scan i in log-time order)."""

    time_s: NDArray[np.float64]
    stamp_ns: NDArray[np.int64]
    headers: NDArray[np.uint8] | list[bytes]
    length_m: NDArray[np.float64]  # (N, actuators), NaN where invalid (Eq 4.2)
    valid: NDArray[np.bool_]
    channels: NDArray[np.float64]  # (N, inputs): inductances picked by the estimator's input names


def _index(names: Sequence[str], wanted: Sequence[str], size: int) -> list[int]:
    """Positions of ``wanted`` in the first ``size`` of ``names`` (-1: absent; the last duplicate wins)."""
    table = {name: i for i, name in enumerate(list(names)[:size])}
    return [table.get(name, -1) for name in wanted]


def _pick(values: NDArray[np.float64], index: list[int], valid: NDArray[np.bool_] | None = None) -> NDArray:
    """Columns ``index`` of ``values`` (NaN where -1 or not valid), as ``InputPicker.pick`` per row."""
    out = np.full((len(values), len(index)), np.nan)
    for j, i in enumerate(index):
        if i >= 0:
            out[:, j] = values[:, i] if valid is None else np.where(valid[:, i], values[:, i], np.nan)
    return out


def _lengths(cal: LengthCalibration, rows: ScanRows) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``lengths_from_scan`` (Eq 4.2 with its validity rules) of N scans of one layout."""
    available = min(rows.inductance_h.shape[1], rows.error_flags.shape[1])
    index = _index(rows.channel_names, cal.channel_names, len(rows.channel_names))
    n = len(rows.inductance_h)
    length, valid = np.full((n, len(index)), np.nan), np.zeros((n, len(index)), bool)
    for k, i in enumerate(index):
        if not 0 <= i < available:
            continue
        low, high = cal.min_inductance_h[k], cal.max_inductance_h[k]
        margin = cal.range_margin_fraction * (high - low)
        inductance = rows.inductance_h[:, i]
        with np.errstate(invalid="ignore"):
            ok = (rows.error_flags[:, i] == 0) & np.isfinite(inductance) & (low - margin <= inductance) \
                & (inductance <= high + margin)
        valid[:, k] = ok
        length[ok, k] = cal.slope_m_per_h[k] * inductance[ok] + cal.offset_m[k]
    return length, valid


def _scans_of_rows(config: ReprocessConfig, rows: ScanRows) -> _Scans:
    length, valid = _lengths(config.calibration, rows)
    size = min(len(rows.channel_names), rows.inductance_h.shape[1], rows.error_flags.shape[1])
    index = _index(rows.channel_names, config.estimator.input_names, size)
    channels = _pick(rows.inductance_h, index, rows.error_flags == 0)
    time_s = rows.stamp_sec.astype(np.float64) + rows.stamp_nanosec.astype(np.float64) * 1e-9
    return _Scans(time_s, rows.stamp_sec * 1_000_000_000 + rows.stamp_nanosec, rows.headers, length, valid, channels)


def _scans_per_message(config: ReprocessConfig, payloads: list[bytes], topic: str) -> _Scans:
    """:func:`_scans_of_rows` for scans of differing layouts: each by the per-message decoder."""
    cal, picker = config.calibration, InputPicker(config.estimator.input_names)
    scans = [cdr.decode_scan(p, topic) for p in payloads]
    lengths = [lengths_from_scan(cal, s.channel_names, s.inductance_h, s.error_flags) for s in scans]
    channels = [picker.pick(s.channel_names, s.inductance_h.tolist(), (s.error_flags == 0).tolist()) for s in scans]
    n, a, m = len(scans), len(cal.channel_names), len(config.estimator.input_names)
    return _Scans(np.array([s.stamp_sec + s.stamp_nanosec * 1e-9 for s in scans], float).reshape(n),
                  np.array([s.stamp_sec * 1_000_000_000 + s.stamp_nanosec for s in scans], np.int64).reshape(n),
                  [s.header_bytes for s in scans], np.array([e.length_m for e in lengths]).reshape(n, a),
                  np.array([e.valid for e in lengths], bool).reshape(n, a), np.array(channels).reshape(n, m))


def _payloads(block: Block, rows: NDArray[np.int64]) -> NDArray[np.uint8] | list[bytes]:
    """The rows' CDR bytes as one (N, L) matrix when there are some and all have one length, else a list."""
    lengths = block.data_length[rows]
    if len(rows) and np.all(lengths == lengths[0]):
        return gather_rows(block.buffer, block.data_offset[rows], int(lengths[0]))
    return [block.buffer[o:o + n].tobytes() for o, n in zip(block.data_offset[rows], lengths)]


def _listed(payloads: NDArray[np.uint8] | list[bytes]) -> list[bytes]:
    return payloads if isinstance(payloads, list) else [row.tobytes() for row in payloads]


def _stamp_fresh(stamp_ns: NDArray[np.int64], now_ns: NDArray[np.int64], config: FreshnessConfig) -> NDArray:
    """:func:`~softinduct_ros.control.freshness.judge_stamp` is FRESH, per scan (log time as the clock)."""
    if not config.enabled:
        return np.ones(len(stamp_ns), bool)
    fresh = now_ns > 0
    if config.max_age_s > 0.0:
        fresh &= stamp_ns > 0
    age_s = (now_ns - stamp_ns) / 1_000_000_000
    if config.max_age_s > 0.0:
        fresh &= ~(age_s > config.max_age_s)
    if config.max_future_s > 0.0:
        fresh &= ~(-age_s > config.max_future_s)
    return fresh


class _Run:
    """One reprocessing: block by block, copies the input's chunks and writes the recomputed records."""

    def __init__(self, reader: BagReader, writer: ChunkFileWriter, layout: _Layout, config: ReprocessConfig) -> None:
        self.reader, self.writer, self.layout, self.config = reader, writer, layout, config
        self.estimator = block_estimator(config.estimator)
        ids = dict(zip(OUTPUT_TYPES, layout.outputs))
        self.records = OutputRecords([ids["actuator_lengths"], ids["joint_states"], ids["joint_estimate"]],
                                     config.estimator.mode.value, config.joint_names,
                                     config.calibration.actuator_names, config.estimator.input_names)
        names = list(reader.topics)
        self._scan_topic = names.index(config.inductance_topic)
        self._pressure_topic = names.index(config.pressures_topic) if config.pressures_topic in names else -2
        self._pressure_index = InputPicker(config.estimator.input_names)
        self._last_pressure: tuple[int, NDArray[np.float64]] | None = None  # log time, (1, inputs) values
        self._actuators = _index(config.calibration.actuator_names, config.estimator.input_names,
                                 len(config.calibration.actuator_names))
        self.scans = self.invalid = self.rejected = 0

    def handle(self, block: Block) -> None:
        """Copy the block's chunks, then reprocess its scans."""
        self._copy(block)
        topic = self.layout.topic_of[block.file_index, block.channel_id]
        scan_rows = np.flatnonzero(topic == self._scan_topic)
        pressures = self._pressures(block, np.flatnonzero(topic == self._pressure_topic), scan_rows)
        if not len(scan_rows):
            return
        payloads = _payloads(block, scan_rows)
        topic_name = self.config.inductance_topic
        decoded = None if isinstance(payloads, list) else decode_scan_rows(payloads, topic_name)
        scans = _scans_of_rows(self.config, decoded) if decoded is not None else \
            _scans_per_message(self.config, _listed(payloads), topic_name)
        log_time = block.log_time_ns[scan_rows]
        fresh = _stamp_fresh(scans.stamp_ns, log_time, self.config.freshness) if self.config.freshness \
            else np.ones(len(log_time), bool)
        self.rejected += int(np.count_nonzero(~fresh))
        self._estimate(_select(scans, fresh), log_time[fresh], pressures[fresh])

    def _copy(self, block: Block) -> None:
        if self.layout.remap is None:
            for raw, messages in block.chunks:
                counts = dict(zip(*np.unique(messages.channel_id, return_counts=True)))
                self.writer.copy_chunk(raw.data, raw.index, {int(k): int(v) for k, v in counts.items()})
            return
        ids = self.layout.remap[block.file_index, block.channel_id].astype(np.uint16)
        records, offsets = _gather_records(block)
        records[offsets + 9] = (ids & 0xFF).astype(np.uint8)
        records[offsets + 10] = (ids >> 8).astype(np.uint8)
        self.writer.write_records(records, offsets, ids, block.log_time_ns)

    def _pressures(self, block: Block, rows: NDArray[np.int64], scan_rows: NDArray[np.int64]) -> NDArray[np.float64]:
        """Per scan, the latest pressures logged before it if at most ``pressure_timeout_s`` old, else NaN."""
        width = len(self.config.estimator.input_names)
        values, times = self._pressure_values(block, rows), block.log_time_ns[rows]
        carried = self._last_pressure
        all_times = np.concatenate([[carried[0] if carried else 0], times])
        all_values = np.vstack([carried[1] if carried else np.full((1, width), np.nan), values])
        latest = np.searchsorted(rows, scan_rows)  # block pressures before each scan; 0: the carried one
        if len(rows):
            self._last_pressure = (int(times[-1]), values[-1:])
        stale = ((latest == 0) & (carried is None)) | \
            (block.log_time_ns[scan_rows] - all_times[latest] > round(self.config.pressure_timeout_s * 1e9))
        used = all_values[latest]
        used[stale] = np.nan
        return used

    def _pressure_values(self, block: Block, rows: NDArray[np.int64]) -> NDArray[np.float64]:
        topic = self.config.pressures_topic
        names = self.config.estimator.input_names
        payloads = _payloads(block, rows)
        decoded = None if isinstance(payloads, list) else decode_pressure_rows(payloads, topic)
        if decoded is not None:
            size = min(len(decoded.names), decoded.pressure_pa.shape[1])
            return _pick(decoded.pressure_pa, _index(decoded.names, names, size))
        messages = [cdr.decode_pressures(p, topic) for p in _listed(payloads)]
        picked = [self._pressure_index.pick(m.names, m.pressure_pa.tolist()) for m in messages]
        return np.array(picked, float).reshape(len(rows), len(names))

    def _estimate(self, scans: _Scans, log_time_ns: NDArray[np.int64], pressures: NDArray[np.float64]) -> None:
        """The calibration and joint_estimator nodes' callbacks on N fresh scans; writes their records."""
        est = self.config.estimator
        nan = np.full((len(log_time_ns), 2), np.nan)
        if est.mode in _LENGTH_MODES:
            x = _pick(scans.length_m, self._actuators, scans.valid)
            pressures = pressures if est.mode is JointMode.REVOLUTE else nan
            if est.mode is JointMode.REVOLUTE and est.revolute.compensate:
                x[~np.all(np.isfinite(pressures), axis=1)] = np.nan  # no compensation without pressures
        else:
            x, pressures = scans.channels, nan
        out = self.estimator.run(scans.time_s, x, pressures)
        self.writer.write_records(*self.records.encode(scans.headers, log_time_ns, scans.length_m, scans.valid, out))
        self.scans += len(log_time_ns)
        self.invalid += int(np.count_nonzero(~np.all(out.valid, axis=1)))


def _select(scans: _Scans, keep: NDArray[np.bool_]) -> _Scans:
    if np.all(keep):
        return scans
    headers = [h for h, k in zip(scans.headers, keep.tolist()) if k] if isinstance(scans.headers, list) \
        else scans.headers[keep]
    return _Scans(scans.time_s[keep], scans.stamp_ns[keep], headers, scans.length_m[keep], scans.valid[keep],
                  scans.channels[keep])


def _gather_records(block: Block) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """The block's message records back to back (a copy) and their offsets."""
    starts = block.record_offset
    sizes = block.data_length + MESSAGE_HEADER_BYTES
    records = b"".join(block.buffer[a:a + n].tobytes() for a, n in zip(starts.tolist(), sizes.tolist()))
    return np.frombuffer(records, np.uint8).copy(), np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)


def _check_topics(reader: BagReader, config: ReprocessConfig) -> None:
    """Raise BagConfigError for a bag without scans, a wrong input type or a taken output topic."""
    scans = reader.topics.get(config.inductance_topic)
    if scans is None:
        raise BagConfigError(f"bag {reader.path} has no {config.inductance_topic} topic (it has "
                             f"{sorted(reader.topics)}); pass the scans' topic with --inductance-topic")
    expected = {config.inductance_topic: cdr.INDUCTANCE_TYPE, config.pressures_topic: cdr.PRESSURES_TYPE}
    for topic, msgtype in expected.items():
        if topic in reader.topics and reader.topics[topic].msgtype != msgtype:
            raise BagConfigError(f"{topic} in {reader.path} is {reader.topics[topic].msgtype}, not {msgtype}")
    if taken := sorted(set(config.output_topics) & set(reader.topics)):
        raise BagConfigError(f"bag {reader.path} already has {taken}; choose another --prefix")




def _topic_records(reader: BagReader, layout: _Layout, config: ReprocessConfig) -> list[TopicRecord]:
    records = [TopicRecord(t.name, t.msgtype, t.serialization_format, t.offered_qos_profiles, t.type_description_hash)
               for t in reader.topics.values()]
    for channel, msgtype in zip(layout.channels[-len(OUTPUT_TYPES):], config.output_topics.values()):
        records.append(TopicRecord(channel.topic, msgtype, "cdr", "", channel.metadata["topic_type_hash"]))
    return records


def _finish(output: Path, writer: ChunkFileWriter, layout: _Layout, topics: list[TopicRecord],
            compression: bool) -> None:
    """The ``rosbag2`` metadata record, the summary, and ``metadata.yaml``, as :class:`BagWriter` writes them."""
    names = {c.id: c.topic for c in layout.channels}
    counts = {t.name: 0 for t in topics}
    counts.update({names[c]: n for c, n in writer.message_counts.items()})
    start_ns, end_ns = writer.time_span_ns
    record = FileRecord(writer.path.name, start_ns, end_ns, counts)
    custom = {"softinduct.chunk_compression": "zstd" if compression else "none",
              "softinduct.writer": f"softinduct {__version__}"}
    writer.add_metadata("rosbag2", {"serialized_metadata": dump_metadata(build_metadata(topics, [record], custom))})
    writer.finish()
    write_metadata(output, build_metadata(topics, [record], custom))


def reprocess_bag(bag: Path | str, output: Path | str, config: ReprocessConfig, *,
                  progress: Progress | None = None, block_messages: int = BLOCK_MESSAGES) -> ReprocessReport:
    """Write ``output``: every message of ``bag`` plus the recomputed topics of ``config``.

    Args:
        bag: the recorded bag (folder or ``.mcap``).
        output: the new bag folder (must not exist or be empty).
        config: calibration, estimator and topic names.
        progress: optional ``progress(done, total)`` callback (messages), after every block.
        block_messages: messages per block (memory bound: about 1 kB per message).

    Returns:
        The counts of what was written.

    Raises:
        BagReadError: the input is missing, truncated, corrupted or not a bag, or a message does
            not decode as its type.
        BagConfigError: no scans topic, a wrong input type, a taken output topic, a non-empty
            output folder.
        BagWriteError: the output cannot be written.

    A run that fails part-way removes its partial output folder.
    """
    started = time.perf_counter()
    output = Path(output)
    with BagReader(bag) as reader, ExitStack() as streams:
        _check_topics(reader, config)
        total = reader.message_count
        layout = _layout(reader, config)
        compression = any(f.compression not in ("", "none") for f in reader.files)
        prepare_bag_dir(output)
        writer = None
        try:
            writer = ChunkFileWriter(output / bag_file_name(output, 0), compression="zstd" if compression else "")
            for schema in layout.schemas:
                writer.add_schema(schema)
            for channel in layout.channels:
                writer.add_channel(channel)
            run = _Run(reader, writer, layout, config)
            files = [streams.enter_context(f.path.open("rb")) for f in reader.files]
            done = 0
            for block in iter_blocks(files, [f.path for f in reader.files], reader.summaries, block_messages):
                run.handle(block)
                done += len(block.log_time_ns)
                if progress is not None and done < total:
                    progress(done, total)
            _finish(output, writer, layout, _topic_records(reader, layout, config), compression)
        except BaseException:
            if writer is not None:
                writer.abort()
            shutil.rmtree(output, ignore_errors=True)  # ours alone: prepare_bag_dir refuses a non-empty folder
            raise
        copied = {name: topic.message_count for name, topic in reader.topics.items()}
    if progress is not None:
        progress(total, total)
    return ReprocessReport(output=output, copied=copied,
                           written={name: run.scans for name in config.output_topics}, scans=run.scans,
                           rejected_scans=run.rejected, invalid_estimates=run.invalid,
                           pressures_used=config.pressures_topic in copied, elapsed_s=time.perf_counter() - started)
