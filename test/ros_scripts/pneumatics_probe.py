"""Drives a running pneumatics node through one scenario and prints one JSON result line.

Usage: pneumatics_probe.py malicious|watchdog|estop|on_setpoint
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from softinduct_msgs.msg import PressureArray

NAMES = ["muscle_1", "muscle_2"]
COMMAND = [0.1e6, 0.05e6]
ESTOP_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Probe:
    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node("pneumatics_probe")
        self.setpoint_pub = self.node.create_publisher(PressureArray, "/pressure_setpoint", 10)
        self.estop_pub = self.node.create_publisher(Bool, "/estop", ESTOP_QOS)
        self.outputs: list[tuple[float, list[float]]] = []
        self.safety: dict[str, str] = {}
        self.levels: list[int] = []
        self.node.create_subscription(PressureArray, "/valve_command", self._on_output, 100)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 20)
        self.payload: tuple[list[str], list[float]] | None = None
        self.last_send_s = math.nan
        self.sent = 0
        self.node.create_timer(0.01, self._send)

    def _on_output(self, msg: PressureArray) -> None:
        self.outputs.append((time.monotonic(), list(msg.pressure_pa)))

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "pneumatics: safety":
                self.safety = {kv.key: kv.value for kv in status.values}
                self.levels.append(status.level[0])

    def _send(self) -> None:
        if self.payload is not None:
            names, values = self.payload
            msg = PressureArray(names=names, pressure_pa=values)
            msg.header.stamp = self.node.get_clock().now().to_msg()
            self.setpoint_pub.publish(msg)
            self.last_send_s = time.monotonic()
            self.sent += 1

    def spin(self, seconds: float, until: Callable[[], bool] = lambda: False) -> bool:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            rclpy.spin_once(self.node, timeout_sec=0.005)
            if until():
                return True
        return False

    def call(self, service: str) -> bool:
        client = self.node.create_client(Trigger, f"/pneumatics/{service}")
        assert client.wait_for_service(timeout_sec=10.0), service
        future = client.call_async(Trigger.Request())
        self.spin(5.0, future.done)
        return bool(future.result().success)

    def latest(self) -> list[float]:
        return self.outputs[-1][1] if self.outputs else []

    def wait_for_node(self) -> None:
        assert self.spin(20.0, lambda: bool(self.outputs) and self.setpoint_pub.get_subscription_count() > 0)

    def settle(self, target: list[float], seconds: float = 2.0) -> bool:
        return self.spin(seconds, lambda: self.latest() == target)


def malicious(probe: Probe) -> dict:
    payloads = [
        (NAMES, [math.nan, 0.1e6]), (NAMES, [1e9, 1e12]), (NAMES, [-5.0, 0.1e6]),
        (NAMES, [0.1e6]), (NAMES, [math.inf, 0.0]), (["a", "b"], COMMAND), (NAMES, [0.1e6] * 3),
        (NAMES, [0.32e6, 0.1e6]),
    ]
    probe.payload = (NAMES, COMMAND)
    reached = probe.settle(COMMAND)
    start = len(probe.outputs)
    for payload in payloads:
        probe.payload = payload
        probe.spin(0.1)
    probe.payload = (NAMES, COMMAND)
    probe.spin(0.6)
    values = [v for _, out in probe.outputs[start:] for v in out]
    return {"reached": reached, "max": max(values), "min": min(values),
            "finite": all(math.isfinite(v) for v in values), "final": probe.latest(),
            "safety": probe.safety, "levels": probe.levels}


def watchdog(probe: Probe) -> dict:
    probe.payload = (NAMES, COMMAND)
    reached = probe.settle(COMMAND)
    probe.spin(0.5)
    probe.payload = None
    last_send = probe.last_send_s
    probe.spin(1.0)
    safe = [t for t, out in probe.outputs if t > last_send and out == [0.0, 0.0]]
    held = [t for t, out in probe.outputs if t > last_send and out == COMMAND]
    return {"reached": reached, "delay_s": (safe[0] - last_send) if safe else None,
            "last_held_s": (held[-1] - last_send) if held else None, "safety": probe.safety}


def estop(probe: Probe) -> dict:
    result: dict = {}
    probe.payload = (NAMES, COMMAND)
    result["reached"] = probe.settle(COMMAND)
    probe.estop_pub.publish(Bool(data=True))
    result["vented_on_estop"] = probe.settle([0.0, 0.0])
    result["reset_while_engaged"] = probe.call("reset_estop")
    probe.estop_pub.publish(Bool(data=False))
    probe.spin(0.5)
    result["after_release"] = probe.latest()
    result["reset_after_release"] = probe.call("reset_estop")
    result["restored"] = probe.settle(COMMAND)
    result["deactivate"] = probe.call("deactivate")
    result["vented_inactive"] = probe.settle([0.0, 0.0])
    result["activate"] = probe.call("activate")
    result["restored_after_activate"] = probe.settle(COMMAND)
    probe.spin(0.3)
    result["safety"] = probe.safety
    return result


def on_setpoint(probe: Probe) -> dict:
    """Set-points every 10 ms for 2 s, then none for 1 s: the commands written in each phase."""
    probe.payload = (NAMES, COMMAND)
    reached = probe.settle(COMMAND)
    sent, written = probe.sent, len(probe.outputs)
    probe.spin(2.0)
    sent, written = probe.sent - sent, len(probe.outputs) - written
    probe.payload = None
    last_send = probe.last_send_s
    probe.spin(1.0)
    after = [t for t, _ in probe.outputs if t > last_send]
    return {"reached": reached, "sent": sent, "written": written, "written_after": len(after),
            "first_after_s": (after[0] - last_send) if after else None}


def main() -> None:
    probe = Probe()
    probe.wait_for_node()
    result = {"malicious": malicious, "watchdog": watchdog, "estop": estop, "on_setpoint": on_setpoint}[sys.argv[1]](probe)
    print(json.dumps(result), flush=True)
    probe.node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
