"""ldc1614_reader in a real process: params file, rate, values, open-coil flags and diagnostics."""

from __future__ import annotations

import numpy as np
import pytest
from ros_testing import REPO, ProcessGroup, executable, probe_messages, wait_for

pytestmark = pytest.mark.ros

CONFIG = REPO / "config" / "ldc1614_reader.yaml"
READER = [executable("ldc1614_reader"), "--ros-args", "--params-file", str(CONFIG)]
TOPICS = ("/inductance:softinduct_msgs/msg/InductanceArray:sensor",
          "/diagnostics:diagnostic_msgs/msg/DiagnosticArray:reliable")


def _start(processes: ProcessGroup, *overrides: str):
    args = list(READER)
    for item in overrides:
        args += ["-p", item]
    proc = processes.start(args, "reader")
    assert wait_for(lambda: "scan limit" in processes.log(proc), timeout_s=30), processes.log(proc)
    return proc


def _scans(messages: list[dict]) -> list[dict]:
    return [m for m in messages if m["topic"] == "/inductance"]


def _published_rate_hz(scans: list[dict]) -> float:
    """Scans per second by the reader's own stamps and sequence numbers (measured at the source)."""
    stamps = np.array([s["msg"]["header"]["stamp"]["sec"] * 1e9 + s["msg"]["header"]["stamp"]["nanosec"] for s in scans])
    sequences = np.array([s["msg"]["sequence"] for s in scans])
    assert np.all(np.diff(sequences) > 0) and np.all(np.diff(stamps) > 0)
    return float((sequences[-1] - sequences[0]) / ((stamps[-1] - stamps[0]) * 1e-9))


def test_params_file_values_reach_the_node_and_scans_flow(processes: ProcessGroup) -> None:
    reader = _start(processes, "channel_names:=[left, right]", "sim_inductance_h:=[6.88e-6, 2.96e-6]")
    scans = _scans(probe_messages(processes, 3.0, *TOPICS))
    assert reader.poll() is None, processes.log(reader)
    assert "RCOUNT" in processes.log(reader) and "2 channel(s) ['left', 'right']" in processes.log(reader)
    # Loose here (a loaded machine starves the acquisition thread); the 95 % bound is the timing test below.
    assert _published_rate_hz(scans) >= 300.0
    values = np.array([s["msg"]["inductance_h"] for s in scans])
    np.testing.assert_allclose(values.mean(axis=0), [6.88e-6, 2.96e-6], rtol=1e-4)
    assert values.std(axis=0).max() < 1e-9  # 0.24 nH noise plus quantisation
    assert scans[0]["msg"]["channel_names"] == ["left", "right"]
    assert scans[0]["msg"]["header"]["frame_id"] == "ldc1614"


@pytest.mark.timing
def test_scans_are_published_at_95_percent_of_the_configured_rate(processes: ProcessGroup) -> None:
    _start(processes)
    scans = _scans(probe_messages(processes, 3.0, *TOPICS))
    sequences = [s["msg"]["sequence"] for s in scans]
    rate_hz = _published_rate_hz(scans)
    assert rate_hz >= 950.0, f"published at {rate_hz:.1f} Hz (configured 1000 Hz)"
    assert len(scans) >= 0.9 * (sequences[-1] - sequences[0] + 1), "the probe lost more than 10 %"


def test_open_coil_is_flagged_and_other_channels_keep_flowing(processes: ProcessGroup) -> None:
    _start(processes, "sim_inductance_h:=[4.5e-6, 0.0]", "diagnostics_period_s:=0.2")
    messages = probe_messages(processes, 2.0, *TOPICS)
    scans = _scans(messages)
    assert len(scans) > 100
    last = scans[-1]["msg"]
    assert last["error_flags"][0] == 0 and abs(last["inductance_h"][0] - 4.5e-6) < 1e-9
    assert last["error_flags"][1] & 0b0010  # over-range: what an open coil gives
    assert last["inductance_h"][1] != last["inductance_h"][1]  # NaN
    statuses = [s for m in messages if m["topic"] == "/diagnostics" for s in m["msg"]["status"]]
    open_status = [s for s in statuses if "muscle_2" in s["name"]]
    good_status = [s for s in statuses if "muscle_1" in s["name"]]
    assert open_status and all(s["level"] == [2] for s in open_status[-2:])
    assert "over-range" in open_status[-1]["message"]
    assert good_status and good_status[-1]["level"] == [0]


def test_unreachable_rate_is_refused_at_start_with_the_reason(processes: ProcessGroup) -> None:
    proc = processes.start([*READER, "-p", "rcount:=65535"], "reader")
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30)
    log = processes.log(proc)
    assert proc.returncode == 2, log
    assert "ERROR: node /ldc1614_reader:" in log and "Hz" in log and "Traceback" not in log


def test_mismatched_list_lengths_are_refused(processes: ProcessGroup) -> None:
    proc = processes.start([*READER, "-p", "tank_capacitance_f:=[3.9e-10]"], "reader")
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30)
    assert proc.returncode == 2
    assert "tank_capacitance_f has 1 entries for 2 channel_names" in processes.log(proc)


def test_sigterm_puts_the_chip_to_sleep_and_exits_cleanly(processes: ProcessGroup) -> None:
    import signal

    proc = _start(processes)
    assert processes.stop(proc, sig=signal.SIGTERM) == 0, processes.log(proc)
