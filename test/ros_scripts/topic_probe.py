"""Records messages of given topics for a while and prints them as JSON lines (one per message).

Usage: topic_probe.py DURATION_S TOPIC:pkg/msg/Type[:sensor|:reliable|:latched] ...
Each line: {"topic": ..., "recv_ns": ..., "msg": {field: value, ...}}. Exits after DURATION_S
(counted from the first message, or from start if none arrives within DURATION_S more).
"""

import importlib
import json
import sys
import time
from typing import Any

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data


def to_plain(value: Any) -> Any:
    if hasattr(value, "get_fields_and_field_types"):
        return {name: to_plain(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, (list, tuple)) or type(value).__name__ in ("array", "ndarray"):
        return [to_plain(v) for v in value]
    return value


def message_type(name: str) -> type:
    package, _, type_name = name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), type_name)


QOS = {
    "sensor": qos_profile_sensor_data,
    "reliable": QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE),
    "latched": QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL),
}


def main() -> None:
    duration_s = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("topic_probe")
    first: list[float] = []

    def callback_for(topic: str):
        def callback(msg: Any) -> None:
            if not first:
                first.append(time.monotonic())
            print(json.dumps({"topic": topic, "recv_ns": time.time_ns(), "msg": to_plain(msg)}), flush=True)
        return callback

    for spec in sys.argv[2:]:
        topic, type_name, *qos = spec.split(":")
        node.create_subscription(message_type(type_name), topic, callback_for(topic), QOS[qos[0] if qos else "reliable"])
    start = time.monotonic()
    while rclpy.ok():
        now = time.monotonic()
        if (first and now - first[0] > duration_s) or (not first and now - start > 2 * duration_s):
            break
        rclpy.spin_once(node, timeout_sec=0.05)
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
