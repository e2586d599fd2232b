"""Watches a running graph and prints one JSON line per message until killed (reliability tests).

Usage: reliability_monitor.py [--inductance]

Lines: ``{"topic": "/pressure_setpoint"|"/valve_command", "t": monotonic_s, "p": [Pa, ...]}`` and
``{"topic": "/diagnostics", "t": ..., "name": status name, "level": int, "message": str}``.
With ``--inductance`` also, once per second, ``{"topic": "/inductance", "t": ..., "first": seq,
"last": seq, "received": n}`` over the scans received since the previous line (sensor QoS): one
JSON line per 1 kHz scan made the monitor itself the slowest subscriber of a soak (it lost a
third of the scans that the chain received). ``t`` is ``time.monotonic()``, the same clock as the test process (CLOCK_MONOTONIC is
system-wide).
"""

from __future__ import annotations

import faulthandler
import json
import signal
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from softinduct_msgs.msg import InductanceArray, PressureArray

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def emit(record: dict) -> None:
    print(json.dumps(record), flush=True)


def pressure_callback(topic: str):
    def callback(msg: PressureArray) -> None:
        emit({"topic": topic, "t": time.monotonic(), "p": list(msg.pressure_pa)})
    return callback


def on_diagnostics(msg: DiagnosticArray) -> None:
    now = time.monotonic()
    for status in msg.status:
        emit({"topic": "/diagnostics", "t": now, "name": status.name, "level": status.level[0],
              "message": status.message, "values": {kv.key: kv.value for kv in status.values}})


class ScanCounter:
    """Sequence numbers of the scans received, summarised into one line per period."""

    def __init__(self) -> None:
        self.first: int | None = None
        self.last = 0
        self.received = 0

    def on_scan(self, msg: InductanceArray) -> None:
        if self.first is None:
            self.first = msg.sequence
        self.last = msg.sequence
        self.received += 1

    def flush(self) -> None:
        if self.first is not None:
            emit({"topic": "/inductance", "t": time.monotonic(), "first": self.first, "last": self.last,
                  "received": self.received})
        self.first, self.received = None, 0


def main() -> None:
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # stack dump for a stall report
    rclpy.init()
    node = rclpy.create_node("reliability_monitor")
    for topic in ("/pressure_setpoint", "/valve_command"):
        node.create_subscription(PressureArray, topic, pressure_callback(topic), RELIABLE)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, RELIABLE)
    if "--inductance" in sys.argv[1:]:
        scans = ScanCounter()
        node.create_subscription(InductanceArray, "/inductance", scans.on_scan, qos_profile_sensor_data)
        node.create_timer(1.0, scans.flush)
    emit({"topic": "ready", "t": time.monotonic()})
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
