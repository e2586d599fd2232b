"""Floods one node with bad inputs (mixed with good ones) and checks what it publishes.

Usage: reliability_garbage.py TARGET DURATION_S
TARGET: calibration | joint_estimator | controller | ldc1614_reader | plant_sim | pneumatics.
Publishes as fast as it can (one bad message after each good one) for DURATION_S, then listens
1 s more and prints one JSON line: messages sent and their rate, outputs seen, outputs that
break the target's safety rule (with an example), and the levels of the target's /diagnostics.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rclpy._rclpy_pybind11 import RCLError
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray

NAMES = ["muscle_1", "muscle_2"]
LIMIT_PA = 0.31e6
BAD_FLOATS = [math.nan, math.inf, -math.inf, -1.0, 1e300]
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def stamp(kind: str) -> Time:
    now = time.time()
    t = {"now": now, "stale": now - 3600.0, "zero": 0.0, "future": now + 3600.0}[kind]
    return Time(sec=int(t), nanosec=int((t % 1.0) * 1e9))


def variants(good: Callable[[list[str], list[float], str], Any], value: float) -> list[Any]:
    """Bad versions of a two-value message built by ``good(names, values, stamp_kind)``."""
    out = [good(NAMES, [bad, value], "now") for bad in BAD_FLOATS]
    out += [good(NAMES, [value], "now"), good(NAMES, [value] * 3, "now"), good(["x", "y"], [value] * 2, "now"),
            good(NAMES[:1], [value] * 2, "now"), good([], [], "now")]
    out += [good(NAMES, [value, value], kind) for kind in ("stale", "zero", "future")]
    return out


def inductance(names: list[str], values: list[float], kind: str) -> InductanceArray:
    msg = InductanceArray(channel_names=names, inductance_h=values, frequency_hz=[3e6] * len(values),
                          data_codes=[1000] * len(values), error_flags=[0] * len(values), sequence=1)
    msg.header.stamp = stamp(kind)
    return msg


def lengths(names: list[str], values: list[float], kind: str) -> ActuatorLengthArray:
    msg = ActuatorLengthArray(names=names, length_m=values, velocity_m_per_s=[0.0] * len(values),
                              valid=[True] * len(values))
    msg.header.stamp = stamp(kind)
    return msg


def pressures(names: list[str], values: list[float], kind: str) -> PressureArray:
    msg = PressureArray(names=names, pressure_pa=values)
    msg.header.stamp = stamp(kind)
    return msg


def estimate(names: list[str], values: list[float], kind: str) -> JointEstimate:
    msg = JointEstimate(joint_names=["alpha"] if values else [], position=values[:1], velocity=[0.0] * len(values[:1]),
                        valid=[True] * len(values[:1]), actuator_names=names, actuator_force_n=values)
    msg.header.stamp = stamp(kind)
    return msg


def reference(names: list[str], values: list[float], kind: str) -> JointState:
    msg = JointState(name=["alpha"], position=values[:1])
    msg.header.stamp = stamp(kind)
    return msg


def finite_pressures(msg: PressureArray) -> bool:
    return all(math.isfinite(p) and 0.0 <= p <= LIMIT_PA for p in msg.pressure_pa)


def sane_lengths(msg: ActuatorLengthArray) -> bool:
    return all((not v) or (math.isfinite(length) and 0.0 < length < 1.0) for v, length in zip(msg.valid, msg.length_m))


def sane_estimate(msg: JointEstimate) -> bool:
    return all((not v) or (math.isfinite(p) and abs(p) < math.pi) for v, p in zip(msg.valid, msg.position))


def sane_inductance(msg: InductanceArray) -> bool:
    return all(f != 0 or (math.isfinite(x) and 0.0 < x < 1e-3) for f, x in zip(msg.error_flags, msg.inductance_h))


# target: (inputs [(topic, type, builder, good value)], output (topic, type, rule))
TARGETS: dict[str, tuple[list[tuple[str, type, Callable, float]], tuple[str, type, Callable]]] = {
    "calibration": ([("/inductance", InductanceArray, inductance, 5e-6)],
                    ("/actuator_lengths", ActuatorLengthArray, sane_lengths)),
    "joint_estimator": ([("/actuator_lengths", ActuatorLengthArray, lengths, 0.24),
                         ("/pressures", PressureArray, pressures, 0.1e6)],
                        ("/joint_estimate", JointEstimate, sane_estimate)),
    "controller": ([("/joint_estimate", JointEstimate, estimate, 0.1), ("/joint_reference", JointState, reference, 0.1),
                    ("/actuator_lengths", ActuatorLengthArray, lengths, 0.24), ("/pressures", PressureArray, pressures, 0.1e6)],
                   ("/pressure_setpoint", PressureArray, finite_pressures)),
    "ldc1614_reader": ([("/sim/coil_inductance", InductanceArray, inductance, 5e-6)],
                       ("/inductance", InductanceArray, sane_inductance)),
    "plant_sim": ([("/valve_command", PressureArray, pressures, 0.1e6)], ("/pressures", PressureArray, finite_pressures)),
    "pneumatics": ([("/pressure_setpoint", PressureArray, pressures, 0.1e6)],
                   ("/valve_command", PressureArray, finite_pressures)),
}


def main() -> None:
    target, duration_s = sys.argv[1], float(sys.argv[2])
    inputs, (out_topic, out_type, rule) = TARGETS[target]
    rclpy.init()
    node = rclpy.create_node("reliability_garbage")
    publishers = [(node.create_publisher(kind, topic, RELIABLE if topic == "/joint_reference" else
                                         qos_profile_sensor_data if "sim" in topic or topic in
                                         ("/inductance", "/actuator_lengths", "/pressures", "/valve_command")
                                         else 10), builder, value) for topic, kind, builder, value in inputs]
    seen = {"outputs": 0, "unsafe": 0, "example": None, "levels": []}

    def on_output(msg: Any) -> None:
        seen["outputs"] += 1
        if not rule(msg):
            seen["unsafe"] += 1
            seen["example"] = seen["example"] or str(msg)[:300]

    def on_diagnostics(msg: DiagnosticArray) -> None:
        seen["levels"] += [s.level[0] for s in msg.status if s.name.startswith(f"{target}:")]

    node.create_subscription(out_type, out_topic, on_output, RELIABLE if out_topic in ("/pressure_setpoint",
                             "/valve_command") else qos_profile_sensor_data)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, RELIABLE)
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p, _, _ in publishers):
        rclpy.spin_once(node, timeout_sec=0.05)
    sent, start = 0, time.monotonic()
    bad = [(pub, variants(builder, value), builder, value) for pub, builder, value in publishers]
    seen["publish_failures"] = 0

    def publish(pub: Any, msg: Any) -> None:
        # Fast DDS refused a write once in a fresh-clone run ("cannot publish data"): a failed send
        # of the sender is counted, not a failure of the node under test.
        try:
            pub.publish(msg)
        except RCLError:
            seen["publish_failures"] += 1

    while time.monotonic() - start < duration_s:
        for pub, messages, builder, value in bad:
            publish(pub, builder(NAMES, [value, value], "now"))
            publish(pub, messages[sent % len(messages)])
        sent += 1
        rclpy.spin_once(node, timeout_sec=0.0)
    elapsed = time.monotonic() - start
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"target": target, "sent_per_topic": 2 * sent, "rate_hz": 2 * sent / elapsed, **seen}), flush=True)
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
