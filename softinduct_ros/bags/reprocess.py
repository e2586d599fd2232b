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

The estimator is stateful (input filter, rate window, fault monitor): it is fed one scan at a
time in log-time order, as the node was; the message codec is :mod:`softinduct_ros.bags.cdr`.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from softinduct_ros.bags import cdr
from softinduct_ros.bags.errors import BagConfigError
from softinduct_ros.bags.reader import BagMessage, BagReader
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.control.freshness import FreshnessConfig, StampVerdict, judge_stamp
from softinduct_ros.estimation.joint import InputPicker, JointEstimator, JointEstimatorConfig, JointMode, JointOutput
from softinduct_ros.estimation.lengths import LengthCalibration, LengthEstimate, lengths_from_scan

__all__ = [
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
#: ``progress(messages_done, messages_total)``, called every :data:`PROGRESS_EVERY` messages and at the end.
Progress = Callable[[int, int], None]
PROGRESS_EVERY = 4096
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


class _Pipeline:
    """The two nodes' callbacks without ROS: scans and pressures in, recomputed messages out."""

    def __init__(self, config: ReprocessConfig) -> None:
        self.config = config
        self._estimator = JointEstimator(config.estimator)
        self._pressures: tuple[int, list[float]] | None = None
        self._timeout_ns = round(config.pressure_timeout_s * 1e9)
        self._nan = [math.nan, math.nan]
        self._lengths = InputPicker(config.estimator.input_names)
        self._channels = InputPicker(config.estimator.input_names)
        self._pressure_inputs = InputPicker(config.estimator.input_names)
        self._compensate = config.estimator.mode is JointMode.REVOLUTE and config.estimator.revolute.compensate

    def on_pressures(self, log_time_ns: int, message: cdr.Pressures) -> None:
        """Keep the latest pressures of the estimator's inputs (NaN where a name is missing)."""
        self._pressures = (log_time_ns, self._pressure_inputs.pick(message.names, message.pressure_pa.tolist()))

    def _fresh_pressures(self, log_time_ns: int) -> list[float]:
        if self._pressures is None or log_time_ns - self._pressures[0] > self._timeout_ns:
            return self._nan
        return self._pressures[1]

    def on_scan(self, log_time_ns: int, scan: cdr.Scan) -> tuple[LengthEstimate, JointOutput]:
        """Lengths (calibration node) and the estimate (joint_estimator node) of one scan."""
        cal, est = self.config.calibration, self.config.estimator
        lengths = lengths_from_scan(cal, scan.channel_names, scan.inductance_h, scan.error_flags)
        time_s = scan.stamp_sec + scan.stamp_nanosec * 1e-9
        if est.mode in _LENGTH_MODES:
            x = self._lengths.pick(cal.actuator_names, lengths.length_m.tolist(), lengths.valid.tolist())
            pressures = self._fresh_pressures(log_time_ns) if est.mode is JointMode.REVOLUTE else self._nan
            if self._compensate and not all(math.isfinite(p) for p in pressures):
                x = self._nan  # no compensation possible without pressures (as the node does)
            return lengths, self._estimator.step(time_s, x, pressures)
        valid = [flags == 0 for flags in scan.error_flags.tolist()]
        x = self._channels.pick(scan.channel_names, scan.inductance_h.tolist(), valid)
        return lengths, self._estimator.step(time_s, x)


class _Run:
    """One reprocessing: copies the input's messages and writes the recomputed ones."""

    def __init__(self, reader: BagReader, writer: BagWriter, config: ReprocessConfig) -> None:
        self.reader, self.writer, self.config = reader, writer, config
        self.pipeline = _Pipeline(config)
        self.topics = {kind: name for kind, name in zip(OUTPUT_TYPES, config.output_topics)}
        self.scans = self.invalid = self.rejected = 0
        self._mode = config.estimator.mode.value
        self._actuators = list(config.calibration.actuator_names)
        self._inputs = list(config.estimator.input_names)

    def handle(self, message: BagMessage) -> None:
        """Copy ``message``; for a scan or pressures, run the pipeline on it."""
        self.writer.write(message.topic, message.data, message.log_time_ns)
        if message.topic == self.config.inductance_topic:
            self._scan(message)
        elif message.topic == self.config.pressures_topic:
            self.pipeline.on_pressures(message.log_time_ns, cdr.decode_pressures(message.data, message.topic))

    def _scan(self, message: BagMessage) -> None:
        scan = cdr.decode_scan(message.data, message.topic)
        freshness = self.config.freshness
        stamp_ns = scan.stamp_sec * 1_000_000_000 + scan.stamp_nanosec
        if freshness is not None and judge_stamp(stamp_ns, message.log_time_ns, freshness) is not StampVerdict.FRESH:
            self.rejected += 1
            return
        lengths, out = self.pipeline.on_scan(message.log_time_ns, scan)
        header = scan.header_bytes
        log_time_ns = message.log_time_ns
        self.writer.write(self.topics["actuator_lengths"], cdr.encode_lengths(
            header, self._actuators, lengths.length_m, lengths.valid), log_time_ns)
        self.writer.write(self.topics["joint_estimate"], cdr.encode_joint_estimate(
            header, self._mode, self.config.joint_names, self._inputs, out), log_time_ns)
        self.writer.write(self.topics["joint_states"], cdr.encode_joint_state(
            header, self.config.joint_names, out.position, out.velocity), log_time_ns)
        self.scans += 1
        self.invalid += int(not np.all(out.valid))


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


def _open_output(reader: BagReader, output: Path, config: ReprocessConfig) -> BagWriter:
    compression = any(f.compression not in ("", "none") for f in reader.files)
    writer = BagWriter(output, compression=compression, typestore=reader.typestore)
    try:
        for topic in reader.topics.values():
            writer.add_topic(topic.name, topic.msgtype, topic.offered_qos_profiles, topic.serialization_format)
        for name, msgtype in config.output_topics.items():
            writer.add_topic(name, msgtype)
    except BaseException:
        writer.close()
        raise
    return writer


def reprocess_bag(bag: Path | str, output: Path | str, config: ReprocessConfig, *,
                  progress: Progress | None = None) -> ReprocessReport:
    """Write ``output``: every message of ``bag`` plus the recomputed topics of ``config``.

    Args:
        bag: the recorded bag (folder or ``.mcap``).
        output: the new bag folder (must not exist or be empty).
        config: calibration, estimator and topic names.
        progress: optional ``progress(done, total)`` callback (messages).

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
    with BagReader(bag) as reader:
        _check_topics(reader, config)
        total = reader.message_count
        with _open_output(reader, Path(output), config) as writer:
            run = _Run(reader, writer, config)
            try:
                for done, message in enumerate(reader.messages(), start=1):
                    run.handle(message)
                    if progress is not None and done % PROGRESS_EVERY == 0:
                        progress(done, total)
            except BaseException:
                writer.close()
                shutil.rmtree(writer.path, ignore_errors=True)  # ours alone: the writer refuses a non-empty folder
                raise
        copied = {name: topic.message_count for name, topic in reader.topics.items()}
    if progress is not None:
        progress(total, total)
    return ReprocessReport(output=Path(output), copied=copied,
                           written={name: run.scans for name in config.output_topics}, scans=run.scans,
                           rejected_scans=run.rejected, invalid_estimates=run.invalid, pressures_used=config.pressures_topic in copied,
                           elapsed_s=time.perf_counter() - started)
