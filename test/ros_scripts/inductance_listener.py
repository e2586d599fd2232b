"""Prints the first N softinduct_msgs/InductanceArray messages on /inductance as JSON lines."""

import json
import sys

import rclpy

from softinduct_msgs.msg import InductanceArray


def main() -> None:
    wanted = int(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("test_inductance_listener")
    received: list[InductanceArray] = []
    node.create_subscription(InductanceArray, "/inductance", received.append, 10)
    while rclpy.ok() and len(received) < wanted:
        rclpy.spin_once(node, timeout_sec=0.1)
    for msg in received:
        print(json.dumps({
            "frame_id": msg.header.frame_id,
            "stamp_ns": msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec,
            "channel_names": list(msg.channel_names),
            "data_codes": [int(c) for c in msg.data_codes],
            "frequency_hz": [float(f) for f in msg.frequency_hz],
            "inductance_h": [float(v) for v in msg.inductance_h],
            "error_flags": [int(f) for f in msg.error_flags],
            "sequence": int(msg.sequence),
        }))
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
