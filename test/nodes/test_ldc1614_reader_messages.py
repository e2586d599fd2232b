"""ldc1614_reader in-process: each published message holds one scan's values (reused message object)."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data

from softinduct_msgs.msg import InductanceArray
from softinduct_ros.ldc1614.conversion import code_to_frequency_hz, frequency_to_inductance_h
from softinduct_ros.nodes.ldc1614_reader import Ldc1614ReaderNode, chip_config


def _spin_until(executor: SingleThreadedExecutor, condition: Callable[[], bool], timeout_s: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not condition():
        executor.spin_once(timeout_sec=0.02)
    return condition()


def test_messages_carry_their_scan_and_follow_frame_id_changes(ros_context: Context) -> None:
    reader = Ldc1614ReaderNode(context=ros_context, parameter_overrides=[
        Parameter("sim_inductance_h", value=[6.88e-6, 0.0]), Parameter("sample_rate_hz", value=250.0)])
    probe = rclpy.create_node("reader_message_probe", context=ros_context)
    received: list[InductanceArray] = []
    probe.create_subscription(InductanceArray, "/inductance", received.append, qos_profile_sensor_data)
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (reader, probe):
        executor.add_node(node)
    try:
        assert _spin_until(executor, lambda: len(received) >= 40)
        reader.set_parameters([Parameter("frame_id", value="coil_frame")])
        assert _spin_until(executor, lambda: received[-1].header.frame_id == "coil_frame")
        config = chip_config(reader.params.values())
    finally:
        executor.shutdown()
        reader.close()
        reader.destroy_node()
        probe.destroy_node()
    codes = np.array([m.data_codes for m in received], dtype=np.uint32)
    flags = np.array([m.error_flags for m in received])
    fin = [c.fin_divider for c in config.channels]
    offset = [c.offset for c in config.channels]
    frequency = code_to_frequency_hz(codes, fin, config.f_ref_all_hz, offset)
    inductance = np.where(flags == 0, frequency_to_inductance_h(frequency, [c.capacitance_f for c in config.channels]),
                          np.nan)
    np.testing.assert_array_equal(np.array([m.frequency_hz for m in received]).view(np.uint64),
                                  frequency.view(np.uint64))
    np.testing.assert_array_equal(np.array([m.inductance_h for m in received]).view(np.uint64),
                                  inductance.view(np.uint64))
    assert len(set(codes[:, 0].tolist())) > 1  # noisy coil: every message has its own values
    assert (flags[:, 0] == 0).all() and (flags[:, 1] & 0b0010).all()  # channel 2 open: over-range
    sequences = [m.sequence for m in received]
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in received]
    assert all(b > a for a, b in itertools.pairwise(sequences))
    assert all(b > a for a, b in itertools.pairwise(stamps))
    assert {m.header.frame_id for m in received} == {"ldc1614", "coil_frame"}
    assert all(list(m.channel_names) == ["muscle_1", "muscle_2"] for m in received)
