"""The calibration node in-process: lengths, validity, stamps, diagnostics, parameter refusal."""

from __future__ import annotations

import math
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.calibration import CalibrationNode


def _exchange(context: Context, scan: InductanceArray | None, overrides: list[Parameter] | None = None
              ) -> tuple[list[ActuatorLengthArray], list[DiagnosticArray]]:
    """Spin the node (publishing ``scan`` unless None) until 3 lengths and a diagnostics report arrive."""
    node = CalibrationNode(context=context, parameter_overrides=overrides or [
        Parameter("diagnostics_period_s", value=0.1)])
    probe = rclpy.create_node("calibration_probe", context=context)
    lengths: list[ActuatorLengthArray] = []
    diagnostics: list[DiagnosticArray] = []
    probe.create_subscription(ActuatorLengthArray, "/actuator_lengths", lengths.append, qos_profile_sensor_data)
    probe.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    pub = probe.create_publisher(InductanceArray, "/inductance", qos_profile_sensor_data)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    executor.add_node(probe)
    wanted_lengths = 3 if scan is not None else 0
    deadline = time.monotonic() + 20.0
    try:
        while time.monotonic() < deadline and (len(lengths) < wanted_lengths or not diagnostics):
            if scan is not None:
                pub.publish(scan)
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.destroy_node()
        probe.destroy_node()
    return lengths, diagnostics


def _scan(inductance: list[float], flags: list[int], names: tuple[str, ...] = ("muscle_1", "muscle_2")) -> InductanceArray:
    msg = InductanceArray(channel_names=list(names), data_codes=[1] * len(names), frequency_hz=[3e6] * len(names),
                          inductance_h=inductance, error_flags=flags, sequence=7)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1234, 5678
    return msg


def test_valid_scan_gives_eq_4_2_lengths_with_the_scan_stamp(ros_context: Context) -> None:
    lengths, _ = _exchange(ros_context, _scan([3.0e-6, 6.0e-6], [0, 0]))
    msg = lengths[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1234, 5678)
    assert list(msg.valid) == [True, True]
    assert msg.length_m[1] == pytest.approx(-14.68e3 * 6.0e-6 + 0.333628)


def test_flagged_and_out_of_range_channels_are_invalid_and_warned(ros_context: Context) -> None:
    lengths, diagnostics = _exchange(ros_context, _scan([9.0e-6, 5.0e-6], [0, InductanceArray.ERROR_AMPLITUDE]))
    assert list(lengths[0].valid) == [False, False]
    assert all(math.isnan(v) for v in lengths[0].length_m)
    statuses = [s for array in diagnostics for s in array.status]
    assert any(s.level == bytes([1]) and "out_of_range" in s.message for s in statuses)


def test_mismatched_channel_names_are_invalid(ros_context: Context) -> None:
    lengths, diagnostics = _exchange(ros_context, _scan([5.0e-6, 5.0e-6], [0, 0], names=("a", "b")))
    assert list(lengths[0].valid) == [False, False]
    assert any("missing_channel" in s.message for array in diagnostics for s in array.status)


def test_inconsistent_calibration_parameters_are_refused(ros_context: Context) -> None:
    with pytest.raises(ConfigurationError, match="slope_m_per_h has 1 entries"):
        CalibrationNode(context=ros_context, parameter_overrides=[Parameter("slope_m_per_h", value=[1.0])])


def test_a_period_without_scans_is_warned_not_reported_ok(ros_context: Context) -> None:
    lengths, diagnostics = _exchange(ros_context, None)
    statuses = [s for array in diagnostics for s in array.status]
    assert not lengths
    assert statuses and all(s.level == bytes([1]) and "no inductance scans" in s.message for s in statuses)
