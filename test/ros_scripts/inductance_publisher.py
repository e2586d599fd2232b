"""Publishes a fixed softinduct_msgs/InductanceArray at 50 Hz with an increasing sequence."""

import math

import rclpy
from rclpy.executors import ExternalShutdownException

from softinduct_msgs.msg import InductanceArray


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("test_inductance_publisher")
    pub = node.create_publisher(InductanceArray, "/inductance", 10)
    count = [0]

    def tick() -> None:
        msg = InductanceArray()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.header.frame_id = "ldc1614"
        msg.channel_names = ["muscle_1", "muscle_2", "open"]
        msg.data_codes = [0x1234567, 0x0ABCDEF, 0xFFFFFFF]
        msg.frequency_hz = [1.0e6, 2.5e6, math.nan]
        msg.inductance_h = [6.88e-6, 2.96e-6, math.nan]
        msg.error_flags = [0, 0, InductanceArray.ERROR_OVER_RANGE | InductanceArray.ERROR_AMPLITUDE]
        msg.sequence = count[0]
        count[0] += 1
        pub.publish(msg)

    node.create_timer(0.02, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
