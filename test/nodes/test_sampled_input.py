"""A side input sampled when needed: the newest message since the last refresh, and how old it is."""

from __future__ import annotations

import time

import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Header

from softinduct_ros.nodes.sampled_input import SampledInput


def test_refresh_hands_over_only_the_newest_message_with_its_age(ros_context: Context) -> None:
    node = rclpy.create_node("sampled_test", context=ros_context)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)
    samples: list[tuple[str, float]] = []
    try:
        sampled = SampledInput(node, Header, "/sampled", qos_profile_sensor_data,
                               lambda msg, delay_s: samples.append((msg.frame_id, delay_s)))
        publisher = node.create_publisher(Header, "/sampled", qos_profile_sensor_data)
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for i in range(5):
            publisher.publish(Header(frame_id=str(i)))
        time.sleep(0.2)
        executor.spin_once(timeout_sec=0.01)  # an executor never takes it
        assert samples == []
        sampled.refresh()
        assert [frame for frame, _ in samples] == ["4"]  # the newest only
        assert 0.15 <= samples[0][1] < 5.0  # it arrived ~0.2 s before the refresh
        sampled.refresh()
        assert len(samples) == 1  # nothing new
        sampled.destroy()
        sampled.destroy()  # idempotent
    finally:
        executor.shutdown()
        node.destroy_node()
