"""Helpers of the recorder/player node tests: a sample bag and an in-test ROS peer.

The peer is an rclpy node in the test process, in the same DDS domain as the child processes
(``ros_env``), that records what it receives (with the monotonic receive time) and calls
``std_srvs/Trigger`` services. Its executor spins in a background thread.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

SAMPLE_QOS = "[{history: keep_last, depth: 100, reliability: reliable, durability: volatile}]"
#: Sample bag: /hdr every 20 ms (frame_id = index), /inductance every 50 ms, over SAMPLE_SPAN_S.
HDR_PERIOD_NS = 20_000_000
IND_PERIOD_NS = 50_000_000
SAMPLE_SPAN_S = 2.0
SAMPLE_START_NS = 1_700_000_000_000_000_000


def write_sample_bag(bag_dir: Path) -> dict[str, int]:
    """Write the sample bag; return the message count per topic."""
    store = default_typestore()
    header = store.types["std_msgs/msg/Header"]
    stamp = store.types["builtin_interfaces/msg/Time"]
    ind = store.types["softinduct_msgs/msg/InductanceArray"]
    span_ns = round(SAMPLE_SPAN_S * 1e9)
    events = [(t, "/hdr") for t in range(0, span_ns + 1, HDR_PERIOD_NS)]
    events += [(t, "/inductance") for t in range(0, span_ns + 1, IND_PERIOD_NS)]
    counts = {"/hdr": 0, "/inductance": 0}
    with BagWriter(bag_dir) as writer:
        writer.add_topic("/hdr", "std_msgs/msg/Header", SAMPLE_QOS)
        writer.add_topic("/inductance", "softinduct_msgs/msg/InductanceArray", SAMPLE_QOS)
        for offset, topic in sorted(events):
            head = header(stamp=stamp(sec=offset // 10**9, nanosec=offset % 10**9),
                          frame_id=str(counts[topic]))
            msg = head if topic == "/hdr" else _scan(ind, head, counts[topic])
            writer.write(topic, bytes(store.serialize_cdr(msg, msg.__msgtype__)),
                         SAMPLE_START_NS + offset)
            counts[topic] += 1
    return counts


def _scan(ind: Any, head: Any, index: int) -> Any:
    import numpy as np

    return ind(header=head, channel_names=["a"], data_codes=np.array([index], np.uint32),
               frequency_hz=np.array([1e6]), inductance_h=np.array([6.88e-6]),
               error_flags=np.array([0], np.uint8), sequence=index)


class Peer:
    """An rclpy node in the test process: subscribes, records receive times, calls services."""

    def __init__(self, context: Context) -> None:
        self.node = rclpy.create_node("bag_test_peer", context=context)
        self.received: dict[str, list[tuple[float, Any]]] = {}
        self._subscriptions: dict[str, Any] = {}
        self._executor = SingleThreadedExecutor(context=context)
        self._executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self._executor.spin_once(timeout_sec=0.05)

    def listen(self, topics: Mapping[str, type], best_effort: bool = False) -> None:
        """Subscribe to ``topics`` (name -> message class)."""
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                         else ReliabilityPolicy.RELIABLE)
        for name, msg_class in topics.items():
            self.received[name] = []
            self._subscriptions[name] = self.node.create_subscription(
                msg_class, name, lambda m, n=name: self.received[n].append((time.monotonic(), m)),
                qos)

    def wait_matched(self, topics: list[str], timeout_s: float = 20.0) -> None:
        """Wait until every subscription in ``topics`` has a publisher; fail the test if not."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if all(self._subscriptions[t].get_publisher_count() for t in topics):
                return
            time.sleep(0.02)
        raise AssertionError(f"no publisher matched {topics} within {timeout_s} s")

    def call(self, service: str, timeout_s: float = 10.0) -> Trigger.Response:
        """Call a std_srvs/Trigger service; fail the test on timeout."""
        client = self.node.create_client(Trigger, service)
        assert client.wait_for_service(timeout_sec=timeout_s), f"no service {service}"
        future = client.call_async(Trigger.Request())
        deadline = time.monotonic() + timeout_s
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert future.done(), f"{service} did not answer within {timeout_s} s"
        return future.result()

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        self._executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(name="peer")
def peer_fixture(ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Peer]:
    """A :class:`Peer` in the DDS domain of the test's child processes."""
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    node = Peer(context)
    try:
        yield node
    finally:
        node.close()
        rclpy.try_shutdown(context=context)
