"""Prints every sensor_msgs/JointState on /joint_reference as a JSON line, as it arrives."""

import json

import rclpy
from rclpy.executors import ExternalShutdownException
from sensor_msgs.msg import JointState


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("reference_listener")

    def on_message(msg: JointState) -> None:
        stamp_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        print(json.dumps({"stamp_s": stamp_s, "name": list(msg.name), "position": list(msg.position)}),
              flush=True)

    node.create_subscription(JointState, "/joint_reference", on_message, 100)
    print("listening", flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
