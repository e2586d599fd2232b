"""A raw DDS subscription read on demand, that no executor takes from."""

from __future__ import annotations

import time

import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import Header

from softinduct_ros.nodes.polled_subscription import PolledSubscription

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def test_take_all_returns_what_arrived_in_order_with_receive_times_and_no_executor_takes_it(
        ros_context: Context) -> None:
    node = rclpy.create_node("polled_test", context=ros_context)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)
    try:
        polled = PolledSubscription(node, Header, "/polled", QOS)
        publisher = node.create_publisher(Header, "/polled", QOS)
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        before_ns = time.time_ns()
        for i in range(30):
            publisher.publish(Header(frame_id=str(i)))
        taken: list[tuple[bytes, int]] = []
        while len(taken) < 30 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)  # the executor runs, yet leaves the messages to us
            taken += polled.take_all(limit=7)  # at most 7 per call
        assert [deserialize_message(data, Header).frame_id for data, _ in taken] == [str(i) for i in range(30)]
        received = [ns for _, ns in taken]
        assert received == sorted(received) and before_ns <= received[0] <= time.time_ns()
        assert polled.take_all(limit=10) == []
        assert not list(node.subscriptions)  # not the node's: no executor sees it
        polled.destroy()
    finally:
        executor.shutdown()
        node.destroy_node()
