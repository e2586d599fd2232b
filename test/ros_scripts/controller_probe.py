"""Feeds a running controller node (revolute_pid) and prints one JSON result line.

Usage: controller_probe.py gains|stale|stamps
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from collections.abc import Callable

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, JointEstimate, PressureArray

NAMES = ["muscle_1", "muscle_2"]
#: nanosec % 1000 of every estimate stamp the probe sends (stamped now, so that it is fresh).
STAMP_MARK_NS = 777
NEUTRAL_LENGTHS_M = [0.23618, 0.24164]


class Probe:
    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node("controller_probe")
        self.reference_pub = self.node.create_publisher(JointState, "/joint_reference", 10)
        self.estimate_pub = self.node.create_publisher(JointEstimate, "/joint_estimate", 10)
        self.lengths_pub = self.node.create_publisher(ActuatorLengthArray, "/actuator_lengths", 10)
        self.outputs: list[tuple[tuple[int, int], list[float]]] = []
        self.diagnostics: list[tuple[int, str]] = []
        self.node.create_subscription(PressureArray, "/pressure_setpoint", self._on_output, 100)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 20)
        self.sending = True
        self.sent_stamps: set[tuple[int, int]] = set()
        self.node.create_timer(0.01, self._send)

    def _on_output(self, msg: PressureArray) -> None:
        self.outputs.append(((msg.header.stamp.sec, msg.header.stamp.nanosec), list(msg.pressure_pa)))

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "controller: control":
                self.diagnostics.append((status.level[0], status.message))

    def _send(self) -> None:
        if not self.sending:
            return
        self.reference_pub.publish(JointState(name=["joint"], position=[0.1]))
        estimate = JointEstimate(joint_names=["joint"], position=[0.0], valid=[True],
                                 actuator_names=NAMES, actuator_force_n=[10.0, 10.0])
        estimate.header.stamp = self.node.get_clock().now().to_msg()
        estimate.header.stamp.nanosec = estimate.header.stamp.nanosec // 1000 * 1000 + STAMP_MARK_NS
        self.sent_stamps.add((estimate.header.stamp.sec, estimate.header.stamp.nanosec))
        self.estimate_pub.publish(estimate)
        self.lengths_pub.publish(ActuatorLengthArray(names=NAMES, length_m=NEUTRAL_LENGTHS_M, valid=[True, True]))

    def spin(self, seconds: float, until: Callable[[], bool] = lambda: False) -> bool:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            rclpy.spin_once(self.node, timeout_sec=0.005)
            if until():
                return True
        return False

    def service(self, kind: type, name: str, request: object) -> object:
        client = self.node.create_client(kind, f"/controller/{name}")
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(request)
        assert self.spin(5.0, future.done)
        return future.result()

    def set_kp(self, value: float) -> tuple[bool, str]:
        parameter = Parameter(name="revolute.kp", value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=value))
        result = self.service(SetParameters, "set_parameters", SetParameters.Request(parameters=[parameter]))
        return result.results[0].successful, result.results[0].reason

    def get_kp(self) -> float:
        result = self.service(GetParameters, "get_parameters", GetParameters.Request(names=["revolute.kp"]))
        return result.values[0].double_value

    def steady(self, seconds: float = 0.3) -> list[float]:
        start = len(self.outputs)
        self.spin(seconds)
        window = [out for _, out in self.outputs[start:]]
        return [statistics.median(v[i] for v in window) for i in range(2)]


def gains(probe: Probe) -> dict:
    result: dict = {"started": probe.spin(20.0, lambda: len(probe.outputs) > 20)}
    result["before"] = probe.steady()
    result["refused"] = probe.set_kp(-1.0)
    result["kp_after_refusal"] = probe.get_kp()
    result["after_refusal"] = probe.steady()
    result["accepted"] = probe.set_kp(60.0)
    result["after_change"] = probe.steady()
    return result


def stamps(probe: Probe) -> dict:
    started = probe.spin(20.0, lambda: len(probe.outputs) > 20)
    return {"started": started, "outputs": len(probe.outputs),
            "foreign_stamps": sorted({stamp for stamp, _ in probe.outputs} - probe.sent_stamps)}


def stale(probe: Probe) -> dict:
    result: dict = {"started": probe.spin(20.0, lambda: len(probe.outputs) > 20)}
    result["ok_before"] = probe.spin(3.0, lambda: bool(probe.diagnostics) and probe.diagnostics[-1][0] == 0)
    result["steady"] = probe.steady()
    probe.sending = False
    count = len(probe.diagnostics)
    result["warned"] = probe.spin(3.0, lambda: any(
        level == 1 and "stale" in text for level, text in probe.diagnostics[count:]))
    result["held"] = probe.steady()
    return result


def main() -> None:
    probe = Probe()
    result = {"gains": gains, "stale": stale, "stamps": stamps}[sys.argv[1]](probe)
    print(json.dumps(result), flush=True)
    probe.node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
