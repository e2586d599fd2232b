"""A replayed bag through the calibration node: old stamps pass with the player's /clock and use_sim_time.

The bag's scans carry their recording-time stamps (years old by the wall clock). With the player
publishing ``/clock`` (``clock_rate_hz``) and calibration on ``use_sim_time``, the stamp check
compares them with the bag's time and lets them through; on the wall clock they are stale.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bag_node_testkit import SAMPLE_QOS, Peer, peer_fixture  # noqa: F401 - the peer fixture
from diagnostic_msgs.msg import DiagnosticArray
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_msgs.msg import ActuatorLengthArray
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

pytestmark = pytest.mark.ros

START_NS = 1_600_000_000 * 10**9  # September 2020
PERIOD_NS = 10_000_000
SCANS = 200  # 2 s of bag


def _write_bag(bag: Path) -> None:
    """Scans stamped 1 ms before their log time, as the recorder logs a live reader."""
    store = default_typestore()
    ind, header, time = (store.types[f"{p}/msg/{n}"] for p, n in (
        ("softinduct_msgs", "InductanceArray"), ("std_msgs", "Header"), ("builtin_interfaces", "Time")))
    with BagWriter(bag) as writer:
        writer.add_topic("/inductance", "softinduct_msgs/msg/InductanceArray", SAMPLE_QOS)
        for i in range(SCANS):
            log_ns = START_NS + i * PERIOD_NS
            sec, nanosec = divmod(log_ns - 1_000_000, 10**9)
            msg = ind(header=header(stamp=time(sec=sec, nanosec=nanosec), frame_id=""),
                      channel_names=["muscle_1", "muscle_2"], data_codes=np.array([1, 1], np.uint32),
                      frequency_hz=np.array([3e6, 3e6]), inductance_h=np.array([5e-6, 5e-6]),
                      error_flags=np.array([0, 0], np.uint8), sequence=i)
            writer.write("/inductance", bytes(store.serialize_cdr(msg, msg.__msgtype__)), log_ns)


def test_replayed_scans_pass_the_stamp_check_on_the_bag_clock(processes: ProcessGroup, peer: Peer,
                                                             tmp_path: Path) -> None:
    bag = tmp_path / "replay"
    _write_bag(bag)
    peer.listen({"/actuator_lengths": ActuatorLengthArray}, best_effort=True)
    peer.listen({"/diagnostics": DiagnosticArray})
    calibration = processes.start([PYTHON, "-m", "softinduct_ros.nodes.calibration", "--ros-args",
                                   "-p", "use_sim_time:=true", "-p", "diagnostics_period_s:=0.2"], "calibration")
    peer.wait_matched(["/actuator_lengths"])
    # /clock is published from the player's start, playback after delay_s: 3 s for the calibration's
    # /clock subscription to match first (with 1.5 s a loaded run once rejected 152 scans as no_clock)
    player = processes.start([PYTHON, "-m", "softinduct_ros.nodes.player", "--ros-args", "-p", f"bag:={bag}",
                              "-p", "clock_rate_hz:=100.0", "-p", "delay_s:=3.0"], "player")
    assert wait_for(lambda: player.poll() is not None, timeout_s=40), processes.log(player)
    lengths = [m for _, m in peer.received["/actuator_lengths"]]
    stamps_ns = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in lengths]
    assert len(lengths) > SCANS // 2, processes.log(calibration)
    assert all(START_NS - 10**9 < s < START_NS + SCANS * PERIOD_NS for s in stamps_ns)
    stale = [kv.value for _, a in peer.received["/diagnostics"] for s in a.status if s.name == "calibration: stamps"
             for kv in s.values if kv.key == "rejected_stale"]
    assert stale and all(v == "0" for v in stale)
    assert processes.stop(calibration) == 0
