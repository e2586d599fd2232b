"""Periodic work on the spinning thread (composed ``--periodic executor``): with in-process delivery
the reader's scan reaches its subscriber inside the poll, on the spinning thread, without a thread."""

from __future__ import annotations

import threading
import time

from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data

from softinduct_msgs.msg import InductanceArray
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.intra_process import enable_local_bus
from softinduct_ros.nodes.ldc1614_reader import Ldc1614ReaderNode
from softinduct_ros.nodes.periodic import run_periodic_on_executor


def test_the_reader_polls_on_the_spinning_thread_and_its_scans_arrive_within_the_poll(ros_context: Context) -> None:
    bus = enable_local_bus(ros_context)
    loops = run_periodic_on_executor(ros_context)
    threads_before = threading.active_count()
    reader = Ldc1614ReaderNode(context=ros_context, parameter_overrides=[
        Parameter("sim_inductance_h", value=[6.88e-6, 7.0e-6]), Parameter("sample_rate_hz", value=500.0)])
    listener = SoftinductNode("periodic_listener", [], context=ros_context)
    in_poll = threading.Event()
    arrivals: list[tuple[int, bool]] = []
    listener.create_subscription(InductanceArray, "/inductance",
                                 lambda msg: arrivals.append((threading.get_ident(), in_poll.is_set())),
                                 qos_profile_sensor_data)
    executor = EventsExecutor(context=ros_context)
    for node in (reader, listener):
        executor.add_node(node)
    bus.bind(executor)
    try:
        assert threading.active_count() == threads_before  # no acquisition thread
        deadline = time.monotonic() + 20.0
        while len(arrivals) < 50 and time.monotonic() < deadline:
            in_poll.set()
            wait_s = loops.run_due()
            in_poll.clear()
            executor.spin_once(timeout_sec=min(0.02, max(0.0, wait_s)))
    finally:
        executor.shutdown()
        reader.close()
        reader.destroy_node()
        listener.destroy_node()
    assert len(arrivals) >= 50
    assert {thread for thread, _ in arrivals} == {threading.get_ident()}
    assert all(within for _, within in arrivals)  # delivered inside run_due: no queue, no task
    assert loops.run_due() == float("inf")  # the closed reader left the loop
