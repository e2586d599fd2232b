"""Real-process graph test: calibration + joint_estimator on a scripted /inductance and /pressures."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate
from softinduct_ros.estimation.bellows import fit_bellows_calibration
from softinduct_ros.estimation.revolute import RevoluteConfig
from softinduct_ros.nodes.joint_estimator import JointEstimatorNode

PROBE = str(REPO / "test" / "ros_scripts" / "estimation_probe.py")


def run_graph(processes: ProcessGroup, kind: str) -> dict[str, list[dict]]:
    """Start calibration + joint_estimator + the probe publisher; collect 10 messages per topic."""
    processes.start([PYTHON, "-m", "softinduct_ros.nodes.calibration"], "calibration")
    processes.start([PYTHON, "-m", "softinduct_ros.nodes.joint_estimator", "--ros-args",
                     "-p", "mode:=revolute"], "joint_estimator")
    processes.start([PYTHON, PROBE, "publish", kind], "publisher")
    listener = processes.start([PYTHON, PROBE, "listen", "10", kind], "listener")
    assert wait_for(lambda: listener.poll() is not None, timeout_s=60), processes.log(listener)
    out: dict[str, list[dict]] = {}
    for line in processes.log(listener).splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            out.setdefault(record.pop("topic"), []).append(record)
    return out


def _is_scan_stamp(stamp: list[int]) -> bool:
    """The probe marks every scan stamp with nanosec % 1000 == 777 (SCAN_STAMP_MARK_NS)."""
    return stamp[1] % 1000 == 777


@pytest.mark.ros
def test_valid_scans_give_lengths_and_joint_states_with_the_scan_stamp(processes: ProcessGroup) -> None:
    out = run_graph(processes, "valid")
    first = out["lengths"][0]
    assert first["valid"] == [True, True]
    assert first["length_m"][0] == pytest.approx(-14.68e3 * 6.5e-6 + 0.333628)
    assert all(_is_scan_stamp(m["stamp"]) for topic in out.values() for m in topic)
    # the listener waited for a valid estimate: the first scans may precede the first /pressures
    assert math.isfinite(out["joint_states"][-1]["position"][0])
    assert out["estimate"][-1]["valid"] == [True]
    assert out["estimate"][-1]["actuator_healthy"] == [True, True]
    assert all(f > 0 for f in out["estimate"][-1]["actuator_force_n"])


@pytest.mark.ros
def test_invalid_scans_give_invalid_lengths_and_estimates(processes: ProcessGroup) -> None:
    out = run_graph(processes, "invalid")
    assert all(m["valid"] == [False, False] for m in out["lengths"])
    assert all(math.isnan(v) for m in out["lengths"] for v in m["length_m"])
    assert all(math.isnan(m["position"][0]) for m in out["joint_states"])
    assert all(m["valid"] == [False] for m in out["estimate"])


# ----------------------------------------------------------------- in-process (one rclpy context)

def _spin_until(context: Context, nodes: list[Node], done: Callable[[], bool], publish: Callable[[], None]) -> None:
    executor = SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + 20.0
    try:
        while time.monotonic() < deadline and not done():
            publish()
            executor.spin_once(timeout_sec=0.02)
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()


def _bellows_parameters() -> list[Parameter]:
    rng = np.random.default_rng(0)
    parts = {t: rng.uniform(-0.3, 0.3, 800) for t in ("u_a", "v_a", "u_b", "v_b")}
    inductance = {"L_1a": 4e-6 * (1 + 0.8 * parts["v_a"]), "L_2a": 4e-6 * (1 - 0.8 * parts["u_a"]),
                  "L_3b": 4e-6 * (1 - 0.8 * parts["v_b"]), "L_4b": 4e-6 * (1 + 0.8 * parts["u_b"])}
    flat = fit_bellows_calibration(inductance, parts).to_parameters()
    flat["mode"] = "bellows"
    return [Parameter(name, value=value) for name, value in flat.items()]


def test_bellows_mode_estimates_halves_with_the_scan_stamp(ros_context: Context) -> None:
    node = JointEstimatorNode(context=ros_context, parameter_overrides=_bellows_parameters())
    probe = rclpy.create_node("bellows_probe", context=ros_context)
    got: list[JointEstimate] = []
    probe.create_subscription(JointEstimate, "/joint_estimate", got.append, 10)
    pub = probe.create_publisher(InductanceArray, "/inductance", qos_profile_sensor_data)
    scan = InductanceArray(channel_names=["L_1a", "L_2a", "L_3b", "L_4b"], data_codes=[1] * 4,
                           frequency_hz=[3e6] * 4, error_flags=[0] * 4,
                           inductance_h=[4e-6 * (1 + 0.8 * 0.1), 4e-6 * (1 - 0.8 * 0.05), 4e-6 * (1 - 0.8 * 0.1),
                                         4e-6 * (1 + 0.8 * 0.05)])
    sent: set[tuple[int, int]] = set()

    def publish() -> None:
        scan.header.stamp = node.get_clock().now().to_msg()
        sent.add((scan.header.stamp.sec, scan.header.stamp.nanosec))
        pub.publish(scan)

    _spin_until(ros_context, [node, probe], lambda: bool(got), publish)
    msg = got[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) in sent
    assert (msg.u_a, msg.v_a, msg.u_b, msg.v_b) == pytest.approx((0.05, 0.1, 0.05, 0.1), abs=1e-6)
    assert list(msg.joint_names) == ["u", "v"] and list(msg.position) == pytest.approx([0.1, 0.2], abs=1e-5)
    assert msg.lateral_offset_x_m > 0.0


def test_biased_muscle_is_flagged_on_diagnostics_and_estimate(ros_context: Context) -> None:
    # A synthetic 100 Hz time base in the stamps (the fault timers run on them): stamp checks off.
    node = JointEstimatorNode(context=ros_context, parameter_overrides=[
        Parameter("compensate", value=False), Parameter("max_stamp_age_s", value=0.0),
        Parameter("max_future_stamp_s", value=0.0)])
    probe = rclpy.create_node("fault_probe", context=ros_context)
    estimates: list[JointEstimate] = []
    warnings: list[str] = []
    probe.create_subscription(JointEstimate, "/joint_estimate", estimates.append, 10)
    probe.create_subscription(DiagnosticArray, "/diagnostics", lambda a: warnings.extend(
        s.message for s in a.status if s.level == bytes([1])), 10)
    pub = probe.create_publisher(ActuatorLengthArray, "/actuator_lengths", qos_profile_sensor_data)
    neutral = RevoluteConfig().neutral_lengths_m
    count = [0]

    def publish() -> None:
        count[0] += 1
        bias = 0.005 if count[0] > 20 else 0.0  # 5 mm on muscle 2 = 11 deg disagreement
        msg = ActuatorLengthArray(names=["muscle_1", "muscle_2"], length_m=[neutral[0], neutral[1] + bias],
                                  velocity_m_per_s=[0.0, 0.0], valid=[True, True])
        msg.header.stamp.sec, msg.header.stamp.nanosec = 100, count[0] * 10_000_000
        pub.publish(msg)

    _spin_until(ros_context, [node, probe], lambda: bool(warnings) and bool(estimates)
                and list(estimates[-1].actuator_healthy) == [True, False], publish)
    assert list(estimates[-1].actuator_healthy) == [True, False]
    assert estimates[-1].valid[0] and estimates[-1].position[0] == pytest.approx(0.0, abs=1e-9)
    assert any("muscle_2" in w for w in warnings)
