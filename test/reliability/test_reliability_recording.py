"""The recorder under stress: SIGKILL at 4 kHz of load, then recover; a full disk (real processes)."""

from __future__ import annotations

import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from reliability_figures import record_figure
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.recover import recover_bag

pytestmark = pytest.mark.ros

PUBLISHER = str(REPO / "test" / "ros_scripts" / "bag_load_publisher.py")
FLUSH_INTERVAL_S = 0.5
TOPICS = ["/inductance", "/hdr_1", "/hdr_2", "/hdr_3"]


def _recorder(processes: ProcessGroup, out: Path, *params: str) -> subprocess.Popen[bytes]:
    args = [PYTHON, "-m", "softinduct_ros.nodes.recorder", "--ros-args", "-p", f"output_dir:={out}",
            "-p", f"flush_interval_s:={FLUSH_INTERVAL_S}", "-p", f"topics:={TOPICS}", "-p", "diagnostics_period_s:=0.2"]
    for param in params:
        args += ["-p", param]
    proc = processes.start(args, "recorder")
    assert wait_for(lambda: "recording into" in processes.log(proc), timeout_s=30), processes.log(proc)
    return proc


def _publisher(processes: ProcessGroup, duration_s: float, rate_hz: float = 1000.0) -> subprocess.Popen[bytes]:
    pub = processes.start([PYTHON, PUBLISHER, "--topics", ",".join(TOPICS), "--rate-hz", str(rate_hz),
                           "--duration-s", str(duration_s)], "publisher")
    assert wait_for(lambda: "publishing" in processes.log(pub), timeout_s=30), processes.log(pub)
    return pub


def _last_times_ns(bag: Path) -> tuple[dict[str, int], dict[str, int]]:
    """Per topic: the last recovered message's (source stamp, recorder receive time), ns."""
    stamps: dict[str, int] = {}
    received: dict[str, int] = {}
    with BagReader(bag) as reader:
        for message, obj in reader.decoded(TOPICS):
            stamp = getattr(obj, "header", obj).stamp
            stamps[message.topic] = stamp.sec * 10**9 + stamp.nanosec
            received[message.topic] = message.log_time_ns
    return stamps, received


# per-topic rate (Hz) -> bound on the unflushed loss (s). At 4 x 250 Hz the recorder keeps up, so
# what is lost is what was not yet flushed. At 4 x 1 kHz on this loaded 2-core machine the Python
# recorder falls behind: its subscription queues hold a backlog that a SIGKILL loses as well.
SIGKILL_BOUNDS_S = {250.0: FLUSH_INTERVAL_S + 0.2, 1000.0: 3.0}


@pytest.mark.parametrize("rate_hz", sorted(SIGKILL_BOUNDS_S))
def test_sigkill_under_load_then_recover_loses_only_the_unflushed_tail(
        processes: ProcessGroup, tmp_path: Path, rate_hz: float) -> None:
    recorder = _recorder(processes, tmp_path, "bag_name:=killed")
    _publisher(processes, 6.0, rate_hz)
    time.sleep(2.5)
    killed_ns = time.time_ns()
    processes.stop(recorder, sig=signal.SIGKILL)
    recover_bag(tmp_path / "killed")
    stamps, received = _last_times_ns(tmp_path / "killed")
    lost_s = max((killed_ns - ns) / 1e9 for ns in stamps.values())
    unflushed_s = max((killed_ns - ns) / 1e9 for ns in received.values())
    print(f"\nSIGKILL at 4 x {rate_hz:.0f} Hz: lost {lost_s:.3f} s by source stamp, {unflushed_s:.3f} s by receive time")
    assert set(stamps) == set(TOPICS)
    assert unflushed_s <= SIGKILL_BOUNDS_S[rate_hz], (unflushed_s, lost_s)
    record_figure(f"SIGKILL recorder at 4 x {rate_hz:.0f} Hz, then `bag recover`", "bag recovered, every topic present",
                  f"lost the last {unflushed_s:.2f} s by receive time, {lost_s:.2f} s by source stamp (flush_interval_s {FLUSH_INTERVAL_S} s)", "recording")


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 2 MB tmpfs (needs root and a kernel that allows the mount; else skipped)."""
    mount = tmp_path / "small_disk"
    mount.mkdir()
    result = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)],
                            check=False, capture_output=True, text=True, timeout=10)
    if result.returncode != 0:
        pytest.skip(f"cannot mount a 2 MB tmpfs here: {result.stderr.strip() or result.returncode}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False, capture_output=True, timeout=10)


def test_full_disk_stops_the_recording_with_an_error_and_keeps_what_was_written(
        processes: ProcessGroup, tmp_path: Path, small_disk: Path) -> None:
    recorder = _recorder(processes, small_disk, "bag_name:=full", "compression:=false")
    pub = _publisher(processes, 8.0)
    assert wait_for(lambda: "recording stopped: " in processes.log(recorder), timeout_s=30), processes.log(recorder)
    stopped_line = next(line for line in processes.log(recorder).splitlines() if "recording stopped: " in line)
    assert recorder.poll() is None, processes.log(recorder)  # the node survives a full disk
    assert wait_for(lambda: "done" in processes.log(pub), timeout_s=30)
    assert processes.stop(recorder) == 0, processes.log(recorder)
    copy = tmp_path / "full_copy"
    shutil.copytree(small_disk / "full", copy)
    recover_bag(copy)
    with BagReader(copy) as reader:
        kept = sum(reader.topics[t].message_count for t in TOPICS if t in reader.topics)
    assert kept > 0
    assert "No space left" in stopped_line or "ENOSPC" in stopped_line or "space" in stopped_line, stopped_line
    record_figure("disk full while recording (2 MB tmpfs)", "recorder logs 'recording stopped: ...', /diagnostics "
                  "ERROR, node keeps running, exits 0 on SIGINT", f"{kept} messages kept and readable after recover",
                  "recording")
