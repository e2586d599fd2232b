"""The calibration node in-process: lengths, validity, stamps, diagnostics, parameter refusal."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray
from softinduct_ros.control.freshness import StampVerdict
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.calibration import CalibrationNode

NS_PER_S = 10**9
SIM_NOW_NS = 1_600_000_000 * NS_PER_S  # a replayed bag's time, far from the wall clock
# Stamp offsets from the node clock (s), and None for an unset (zero) stamp, per rejection reason.
REJECTED_OFFSETS = {StampVerdict.STALE: -2.0, StampVerdict.FUTURE: 1.0, StampVerdict.UNSTAMPED: None}
Stamper = Callable[[InductanceArray], None]
Statuses = list[DiagnosticStatus]


def _stamp_at(offset_s: float | None, clock_ns: Callable[[], int] = time.time_ns) -> Stamper:
    """Stamp each published scan ``offset_s`` from ``clock_ns()`` (None: leave the stamp at 0)."""
    def stamp(scan: InductanceArray) -> None:
        ns = 0 if offset_s is None else clock_ns() + round(offset_s * NS_PER_S)
        scan.header.stamp.sec, scan.header.stamp.nanosec = divmod(ns, NS_PER_S)
    return stamp


def _statuses(diagnostics: list[DiagnosticArray], component: str) -> Statuses:
    return [s for array in diagnostics for s in array.status if s.name == f"calibration: {component}"]


def _rejected(diagnostics: list[DiagnosticArray]) -> bool:
    return any(s.level == bytes([1]) for s in _statuses(diagnostics, "stamps"))


def _exchange(context: Context, scan: InductanceArray | None, overrides: list[Parameter] | None = None,
              stamper: Stamper | None = None, until: Callable[[list, list], bool] | None = None,
              clock_ns: int | None = None) -> tuple[list[ActuatorLengthArray], list[DiagnosticArray]]:
    """Spin the node, publishing ``scan`` (restamped by ``stamper``) unless None, and ``/clock`` at
    ``clock_ns`` when given, until ``until(lengths, diagnostics)`` (default: 3 lengths and a report)."""
    node = CalibrationNode(context=context, parameter_overrides=[
        Parameter("diagnostics_period_s", value=0.1), *(overrides or [])])
    probe = rclpy.create_node("calibration_probe", context=context)
    lengths: list[ActuatorLengthArray] = []
    diagnostics: list[DiagnosticArray] = []
    probe.create_subscription(ActuatorLengthArray, "/actuator_lengths", lengths.append, qos_profile_sensor_data)
    probe.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    pub = probe.create_publisher(InductanceArray, "/inductance", qos_profile_sensor_data)
    clock_pub = probe.create_publisher(Clock, "/clock", 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    executor.add_node(probe)
    wanted_lengths = 3 if scan is not None else 0
    done = until or (lambda out, diag: len(out) >= wanted_lengths and bool(diag))
    deadline = time.monotonic() + 20.0
    try:
        while time.monotonic() < deadline and not done(lengths, diagnostics):
            if clock_ns is not None:
                clock_pub.publish(Clock(clock=Time(sec=clock_ns // NS_PER_S, nanosec=clock_ns % NS_PER_S)))
            if scan is not None:
                (stamper or _stamp_at(0.0))(scan)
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
    return msg


def test_valid_scan_gives_eq_4_2_lengths_with_the_scan_stamp(ros_context: Context) -> None:
    scan = _scan([3.0e-6, 6.0e-6], [0, 0])
    sent: list[tuple[int, int]] = []

    def stamp_and_remember(msg: InductanceArray) -> None:
        _stamp_at(0.0)(msg)
        sent.append((msg.header.stamp.sec, msg.header.stamp.nanosec))

    lengths, _ = _exchange(ros_context, scan, stamper=stamp_and_remember)
    msg = lengths[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) in sent
    assert list(msg.valid) == [True, True]
    assert msg.length_m[1] == pytest.approx(-14.68e3 * 6.0e-6 + 0.333628)


@pytest.mark.parametrize("verdict", sorted(REJECTED_OFFSETS, key=lambda v: v.value))
def test_scan_with_a_bad_stamp_is_dropped_and_warned(ros_context: Context, verdict: StampVerdict) -> None:
    lengths, diagnostics = _exchange(ros_context, _scan([5.0e-6, 5.0e-6], [0, 0]),
                                     stamper=_stamp_at(REJECTED_OFFSETS[verdict]),
                                     until=lambda _, diag: _rejected(diag))
    warned = [s for s in _statuses(diagnostics, "stamps") if s.level == bytes([1])]
    assert not lengths
    assert warned and verdict.value in warned[0].message
    assert {kv.key: kv.value for kv in warned[0].values}[f"rejected_{verdict.value}"] != "0"


def test_disabled_stamp_check_passes_a_replayed_stamp_through(ros_context: Context) -> None:
    off = [Parameter("max_stamp_age_s", value=0.0), Parameter("max_future_stamp_s", value=0.0)]
    lengths, diagnostics = _exchange(ros_context, _scan([5.0e-6, 5.0e-6], [0, 0]), off,
                                     stamper=lambda msg: None)
    assert (lengths[0].header.stamp.sec, lengths[0].header.stamp.nanosec) == (0, 0)
    assert not _rejected(diagnostics)


def test_under_sim_time_stamps_are_judged_by_clock(ros_context: Context) -> None:
    scan = _scan([5.0e-6, 5.0e-6], [0, 0])
    lengths, _ = _exchange(ros_context, scan, [Parameter("use_sim_time", value=True)],
                           stamper=_stamp_at(-0.01, lambda: SIM_NOW_NS), clock_ns=SIM_NOW_NS)
    assert len(lengths) >= 3
    assert lengths[0].header.stamp.sec == SIM_NOW_NS // NS_PER_S - 1


def test_under_sim_time_wall_clock_stamps_are_rejected(ros_context: Context) -> None:
    lengths, diagnostics = _exchange(ros_context, _scan([5.0e-6, 5.0e-6], [0, 0]),
                                     [Parameter("use_sim_time", value=True)], clock_ns=SIM_NOW_NS,
                                     until=lambda _, diag: _rejected(diag))
    assert not lengths
    assert _rejected(diagnostics)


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
    statuses = [s for name in ("muscle_1", "muscle_2") for s in _statuses(diagnostics, name)]
    assert not lengths
    assert statuses and all(s.level == bytes([1]) and "no inductance scans" in s.message for s in statuses)


def _value(status: DiagnosticStatus, key: str) -> str:
    return next(kv.value for kv in status.values if kv.key == key)


def test_sequence_gaps_are_counted_as_missed_scans(ros_context: Context) -> None:
    scan = _scan([4.0e-6, 5.0e-6], [0, 0])
    sequences = iter([0, 1, 2, *range(10, 10_000)])  # 3..9 never published: 7 scans lost upstream

    def stamp_and_number(msg: InductanceArray) -> None:
        _stamp_at(0.0)(msg)
        msg.sequence = next(sequences)

    def reported(_lengths: list, diagnostics: list) -> bool:
        return sum(int(_value(s, "scans_missed")) for s in _statuses(diagnostics, "muscle_1")) >= 7

    _, diagnostics = _exchange(ros_context, scan, stamper=stamp_and_number, until=reported)
    statuses = _statuses(diagnostics, "muscle_1")
    assert sum(int(_value(s, "scans_missed")) for s in statuses) >= 7
    assert any("scans missed (sequence gaps)" in s.message for s in statuses)


def test_a_restarted_or_wrapping_sequence_is_no_loss(ros_context: Context) -> None:
    node = CalibrationNode(context=ros_context)
    try:
        for sequence in (0xFFFFFFFE, 0xFFFFFFFF, 0, 1, 5, 0, 1):  # wraps, loses 2..4, restarts at 0
            node._count_gap(sequence)
        assert node._missed == 3
    finally:
        node.destroy_node()
