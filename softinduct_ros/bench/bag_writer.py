"""Throughput of BagWriter on small messages vs rosbags' own MCAP Writer, same bytes, same run.

Four topics round robin (std_msgs/Header, std_msgs/Bool, a 4-channel InductanceArray and a
4-actuator PressureArray: 5–200 B of CDR each), timed from the first write to the end of close
(index, summary, metadata.yaml), with and without zstd chunk compression. BagWriter also fsyncs
once per flush interval (1 s); rosbags' writer never fsyncs.

Also the time a flush keeps the caller's thread (in the all-in-one deployment: the control loop's)
for one second of a 1 kHz graph's messages, with the chunk left to the file's writer thread
(``flush(wait=False)``, what the recorder does) and, as the baseline, waited for.

Run: ``.venv/bin/python -m softinduct_ros.bench.bag_writer [n_messages]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter

from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

__all__ = ["main", "sample_payloads"]


def sample_payloads() -> list[tuple[str, str, bytes]]:
    """Return (topic, msgtype, CDR bytes) of the four benchmark topics."""
    store = default_typestore()
    types = store.types
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=1, nanosec=2), frame_id="base"
    )
    scan = types["softinduct_msgs/msg/InductanceArray"](
        header=header,
        channel_names=[f"muscle_{i}" for i in range(4)],
        data_codes=np.arange(4, dtype=np.uint32),
        frequency_hz=np.full(4, 3.2e6),
        inductance_h=np.full(4, 4.5e-6),
        error_flags=np.zeros(4, dtype=np.uint8),
        sequence=7,
    )
    pressures = types["softinduct_msgs/msg/PressureArray"](
        header=header, names=[f"muscle_{i}" for i in range(4)], pressure_pa=np.full(4, 1.5e5)
    )
    messages = [
        ("/header", "std_msgs/msg/Header", header),
        ("/estop", "std_msgs/msg/Bool", types["std_msgs/msg/Bool"](data=False)),
        ("/inductance", "softinduct_msgs/msg/InductanceArray", scan),
        ("/pressures", "softinduct_msgs/msg/PressureArray", pressures),
    ]
    return [
        (topic, msgtype, bytes(store.serialize_cdr(msg, msgtype)))
        for topic, msgtype, msg in messages
    ]


def _run_softinduct(
    bag_dir: Path, payloads: list[tuple[str, str, bytes]], count: int, compression: bool
) -> float:
    start = time.perf_counter()
    with BagWriter(bag_dir, compression=compression) as writer:
        for topic, msgtype, _ in payloads:
            writer.add_topic(topic, msgtype)
        for index in range(count):
            topic, _, data = payloads[index % len(payloads)]
            writer.write(topic, data, 1_000_000 * index)
    return time.perf_counter() - start


def _run_rosbags(
    bag_dir: Path, payloads: list[tuple[str, str, bytes]], count: int, compression: bool
) -> float:
    store = default_typestore()
    start = time.perf_counter()
    writer = RosbagsWriter(bag_dir, version=9, storage_plugin=StoragePlugin.MCAP)
    if compression:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        connections = [writer.add_connection(t, m, typestore=store) for t, m, _ in payloads]
        for index in range(count):
            slot = index % len(payloads)
            writer.write(connections[slot], 1_000_000 * index, payloads[slot][2])
    return time.perf_counter() - start


def _measure(
    run: Callable[[Path, list[tuple[str, str, bytes]], int, bool], float],
    payloads: list[tuple[str, str, bytes]],
    count: int,
    compression: bool,
) -> dict[str, float]:
    """Return msg/s, MB/s (payload) and bag size of the best of two runs."""
    mean_size = sum(len(p[2]) for p in payloads) / len(payloads)
    times, size = [], 0
    for attempt in range(2):
        with tempfile.TemporaryDirectory() as tmp:
            bag_dir = Path(tmp) / f"bench{attempt}"
            times.append(run(bag_dir, payloads, count, compression))
            size = sum(p.stat().st_size for p in bag_dir.iterdir())
    best = min(times)
    return {
        "msg_per_s": count / best,
        "mb_per_s": count * mean_size / best / 1e6,
        "bag_bytes": size,
    }


def flush_stall_ms(payloads: list[tuple[str, str, bytes]], per_flush: int = 6_000,
                   flushes: int = 10) -> dict[str, dict[str, float]]:
    """Median and longest time in the caller's ``flush`` (ms), without and with waiting for the disk."""
    results = {}
    for label, wait in (("no_wait", False), ("wait", True)):
        with tempfile.TemporaryDirectory() as tmp:
            stalls = []
            with BagWriter(Path(tmp) / "stall", flush_interval_s=3600.0) as writer:
                for topic, msgtype, _ in payloads:
                    writer.add_topic(topic, msgtype)
                for flush in range(flushes):
                    for index in range(per_flush):
                        topic, _, data = payloads[index % len(payloads)]
                        writer.write(topic, data, 1_000_000 * (flush * per_flush + index))
                    start = time.perf_counter()
                    writer.flush(wait=wait)
                    stalls.append((time.perf_counter() - start) * 1e3)
                    time.sleep(0.01)  # let the writer thread finish, as a real second of data would
        results[label] = {"median_ms": float(np.median(stalls)), "max_ms": max(stalls)}
    return results


def main(n_messages: int = 200_000) -> dict[str, Any]:
    """Run the benchmark, print a table and return the figures."""
    payloads = sample_payloads()
    results: dict[str, Any] = {
        "n_messages": n_messages,
        "mean_payload_bytes": sum(len(p[2]) for p in payloads) / 4,
    }
    rows = []
    for compression in (True, False):
        label = "zstd" if compression else "none"
        ours = _measure(_run_softinduct, payloads, n_messages, compression)
        theirs = _measure(_run_rosbags, payloads, n_messages, compression)
        ratio = ours["msg_per_s"] / theirs["msg_per_s"]
        results[label] = {"softinduct": ours, "rosbags": theirs, "ratio": ratio}
        rows.append((label, ours, theirs, ratio))
    results["flush_stall"] = stall = flush_stall_ms(payloads)
    mean_bytes = results["mean_payload_bytes"]
    print(f"BagWriter vs rosbags Writer (MCAP), {n_messages} messages, mean {mean_bytes:.0f} B")
    header = ("chunks", "softinduct msg/s", "MB/s", "rosbags msg/s", "MB/s", "ratio")
    print("{:<7} {:>17} {:>7} {:>14} {:>7} {:>6}".format(*header))
    for label, ours, theirs, ratio in rows:
        print(
            f"{label:<7} {ours['msg_per_s']:>17,.0f} {ours['mb_per_s']:>7.2f} "
            f"{theirs['msg_per_s']:>14,.0f} {theirs['mb_per_s']:>7.2f} {ratio:>6.2f}"
        )
    print("caller's time in flush, 6,000 messages (1 s at 1 kHz), zstd: "
          f"{stall['no_wait']['median_ms']:.2f} ms median, {stall['no_wait']['max_ms']:.2f} max, left to the writer "
          f"thread; {stall['wait']['median_ms']:.2f} / {stall['wait']['max_ms']:.2f} ms waited for")
    return results


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
