"""Throughput of ``softinduct bag reprocess`` and where its time goes.

A synthetic recording (written with rosbags' serializer, not our codec): ``/inductance`` scans of
four channels at ``rate_hz`` (two muscles swept sinusoidally across the seed's 2.96-6.88 uH
calibrated range, two spare channels) and ``/pressures`` at a quarter of that rate, reprocessed in
the revolute mode with the node defaults (compliance compensation, fault detection, 5-point
moving-average rates). The issue's target is one hour of 1 kHz four-channel data in <= 60 s,
i.e. 3.6 million scans (plus 0.9 million pressures); the figure extrapolates the measured
seconds per scan to that, from wall time and from the process's CPU time (on a shared machine
the wall time includes waiting for a core). The breakdown times each stage alone on the same
blocks: reading the chunks into message tables, decoding the scans as a matrix, the calibration
core (Eq 4.2 on columns), the block estimator (and, for comparison, ``JointEstimator.step`` per
scan on the first 2000 scans of each block), encoding the three outputs as MCAP records; the
rest of the run is copying chunks, compressing and writing.

Run: ``.venv/bin/python -m softinduct_ros.bench.reprocess [seconds] [rate_hz]``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np

from softinduct_ros.bags import cdr
from softinduct_ros.bags.cdrblock import OutputRecords, decode_scan_rows
from softinduct_ros.bags.chunks import gather_rows, iter_blocks
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.reprocess import ReprocessConfig, _lengths, _scans_of_rows, reprocess_bag
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.estimation.batch import BatchJointEstimator, StepwiseJointEstimator
from softinduct_ros.estimation.joint import JointEstimatorConfig, JointMode
from softinduct_ros.estimation.lengths import LengthCalibration

__all__ = ["HOUR_SCANS", "default_config", "main", "run", "write_synthetic_bag"]

#: Scans in one hour of 1 kHz data (the issue's target: reprocessed in <= 60 s).
HOUR_SCANS = 3_600_000
TARGET_S = 60.0
CHANNELS = ("muscle_1", "muscle_2", "spare_1", "spare_2")
_START_NS = 1_700_000_000_000_000_000


def default_config() -> ReprocessConfig:
    """The revolute joint with the calibration node's defaults (seed Eq 4.2 for both muscles)."""
    names = CHANNELS[:2]
    calibration = LengthCalibration(names, names, (-14.68e3,) * 2, (0.333628,) * 2, (2.96e-6,) * 2, (6.88e-6,) * 2)
    return ReprocessConfig(calibration, JointEstimatorConfig(JointMode.REVOLUTE, names))


def write_synthetic_bag(bag_dir: Path, seconds: float, rate_hz: float = 1000.0) -> Path:
    """Write the module docstring's recording: ``seconds`` of scans at ``rate_hz``, pressures at rate / 4."""
    store = default_typestore()
    types = store.types
    scan_type, pressure_type = types[cdr.INDUCTANCE_TYPE], types[cdr.PRESSURES_TYPE]
    with BagWriter(bag_dir, typestore=store) as writer:
        writer.add_topic("/inductance", cdr.INDUCTANCE_TYPE)
        writer.add_topic("/pressures", cdr.PRESSURES_TYPE)
        for i in range(round(seconds * rate_hz)):
            t_s = i / rate_hz
            ns = _START_NS + round(t_s * 1e9)
            header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
                sec=ns // 10**9, nanosec=ns % 10**9), frame_id="ldc1614")
            swing = 1.6e-6 * np.sin(2 * np.pi * 0.5 * t_s)
            inductance = np.array([4.9e-6 + swing, 4.9e-6 - swing, 4.0e-6, 4.0e-6])
            scan = scan_type(header=header, channel_names=list(CHANNELS), data_codes=np.arange(4, dtype=np.uint32),
                             frequency_hz=1 / (2 * np.pi * np.sqrt(inductance * 390e-12)), inductance_h=inductance,
                             error_flags=np.zeros(4, np.uint8), sequence=i % 2**32)
            if i % 4 == 0:  # a pressure sample, logged just before the scan of the same time
                pressures = pressure_type(header=header, names=list(CHANNELS[:2]),
                                          pressure_pa=np.array([1.5e5 + 1e5 * np.sin(t_s), 1.5e5 - 1e5 * np.sin(t_s)]))
                writer.write("/pressures", bytes(store.serialize_cdr(pressures, cdr.PRESSURES_TYPE)), ns)
            writer.write("/inductance", bytes(store.serialize_cdr(scan, cdr.INDUCTANCE_TYPE)), ns)
    return bag_dir


def _timed(action: Callable[[], Any]) -> float:
    started = time.perf_counter()
    action()
    return time.perf_counter() - started


def _recorded_pressures(bag: Path, blocks: list[Any], channel: int) -> list[np.ndarray]:
    """Per block, each scan's latest recorded pressures (no timeout: every pressure here is fresh)."""
    with BagReader(bag) as reader:
        recorded = [(m.log_time_ns, cdr.decode_pressures(m.data).pressure_pa) for m in reader.messages(["/pressures"])]
    times = np.array([t for t, _ in recorded])
    values = np.vstack([np.full((1, 2), np.nan), *[v[None, :] for _, v in recorded]])
    return [values[np.searchsorted(times, b.log_time_ns[b.channel_id == channel], side="right")]
            for b in blocks if np.any(b.channel_id == channel)]


def _stages(bag: Path, config: ReprocessConfig) -> dict[str, float]:
    """Seconds of each stage alone over the bag's scans (the breakdown of the module docstring)."""
    with BagReader(bag) as reader, ExitStack() as stack:
        streams = [stack.enter_context(f.path.open("rb")) for f in reader.files]
        paths = [f.path for f in reader.files]
        read_s = _timed(lambda: list(iter_blocks(streams, paths, reader.summaries)))
        blocks = list(iter_blocks(streams, paths, reader.summaries))
        channel = next(c.id for c in reader.summaries[0].channels.values() if c.topic == "/inductance")
    rows = [gather_rows(b.buffer, b.data_offset[b.channel_id == channel], int(b.data_length[b.channel_id == channel][0]))
            for b in blocks if np.any(b.channel_id == channel)]
    decode_s = _timed(lambda: [decode_scan_rows(r, "/inductance") for r in rows])
    decoded = [decode_scan_rows(r, "/inductance") for r in rows]
    scans = [_scans_of_rows(config, d) for d in decoded]
    calibration_s = _timed(lambda: [_lengths(config.calibration, d) for d in decoded])
    pressures = _recorded_pressures(bag, blocks, channel)
    inputs = [s.length_m for s in scans]
    batch_s = _timed(lambda: [e.run(s.time_s, x, p) for e in [BatchJointEstimator(config.estimator)]
                              for s, x, p in zip(scans, inputs, pressures)])
    stepwise = StepwiseJointEstimator(config.estimator)
    step_s = _timed(lambda: [stepwise.run(s.time_s[:2000], x[:2000], p[:2000]) for s, x, p in zip(scans, inputs,
                                                                                                   pressures)])
    step_n = sum(min(len(s.time_s), 2000) for s in scans)
    total = sum(len(s.time_s) for s in scans)
    estimator = BatchJointEstimator(config.estimator)
    outputs = [estimator.run(s.time_s, x, p) for s, x, p in zip(scans, inputs, pressures)]
    records = OutputRecords([10, 11, 12], "revolute", config.joint_names, config.calibration.actuator_names,
                            config.estimator.input_names)
    encode_s = _timed(lambda: [records.encode(s.headers, s.stamp_ns, s.length_m, s.valid, o)
                               for s, o in zip(scans, outputs)])
    return {"read (chunks -> message tables, all topics)": read_s,
            "decode /inductance (cdrblock, matrix)": decode_s,
            "calibration core (Eq 4.2, columns)": calibration_s,
            "estimator core (BatchJointEstimator.run)": batch_s,
            "estimator per step (JointEstimator.step, for comparison)": step_s / max(step_n, 1) * total,
            "encode 3 outputs as MCAP records (cdrblock)": encode_s}


def run(seconds: float = 20.0, rate_hz: float = 1000.0, workdir: Path | None = None) -> dict[str, Any]:
    """Write the synthetic bag, reprocess it, time the stages; returns the figures."""
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        bag = write_synthetic_bag(Path(tmp) / "input", seconds, rate_hz)
        config = default_config()
        cpu_started = time.process_time()
        report = reprocess_bag(bag, Path(tmp) / "output", config)
        cpu_s = time.process_time() - cpu_started
        stages = _stages(bag, config)
    messages = sum(report.copied.values())
    per_scan_s = report.elapsed_s / max(report.scans, 1)
    hour_s = per_scan_s * HOUR_SCANS
    cpu_hour_s = cpu_s / max(report.scans, 1) * HOUR_SCANS
    return {"scans": report.scans, "input_messages": messages, "elapsed_s": report.elapsed_s, "cpu_s": cpu_s,
            "cpu_per_scan_us": cpu_s / max(report.scans, 1) * 1e6, "hour_at_1khz_cpu_s": cpu_hour_s,
            "load_average": os.getloadavg()[0],
            "input_msgs_per_s": messages / report.elapsed_s, "scans_per_s": report.scans / report.elapsed_s,
            "per_scan_us": per_scan_s * 1e6, "hour_at_1khz_s": hour_s, "target_s": TARGET_S,
            "target_met": hour_s <= TARGET_S,
            "stages_us_per_scan": {name: s / max(report.scans, 1) * 1e6 for name, s in stages.items()}}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Print the figures; arguments ``[seconds] [rate_hz]`` of the synthetic recording."""
    args = list(sys.argv[1:] if argv is None else argv)
    result = run(float(args[0]) if args else 20.0, float(args[1]) if len(args) > 1 else 1000.0)
    print(f"bag reprocess: {result['scans']} scans + pressures ({result['input_messages']} input messages) "
          f"in {result['elapsed_s']:.2f} s ({result['cpu_s']:.2f} s CPU)")
    print(f"  {result['scans_per_s']:.0f} scans/s, {result['input_msgs_per_s']:.0f} input msg/s, "
          f"{result['per_scan_us']:.1f} us per scan")
    print(f"  one hour at 1 kHz (4 channels): {result['hour_at_1khz_s']:.0f} s extrapolated "
          f"(target {TARGET_S:.0f} s: {'met' if result['target_met'] else 'MISSED'}); from CPU time "
          f"{result['cpu_per_scan_us']:.1f} us per scan: {result['hour_at_1khz_cpu_s']:.0f} s "
          f"(load average {result['load_average']:.2f}: wall time includes waiting for a core)")
    for name, us in result["stages_us_per_scan"].items():
        print(f"  {name:<50} {us:7.1f} us/scan")
    return result


if __name__ == "__main__":
    main()
