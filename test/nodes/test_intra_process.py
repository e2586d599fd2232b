"""In-process delivery between the nodes of one context (softinduct_ros.nodes.intra_process)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import serialize_message
from std_msgs.msg import Int32, String

from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.intra_process import LocalBus, LocalPublisher, LocalSubscription, enable_local_bus

EXECUTORS: dict[str, Callable[..., Executor]] = {"single": SingleThreadedExecutor, "events": EventsExecutor}


class _Graph:
    """Nodes on one context with a bus, an executor bound to this thread, and cleanup."""

    def __init__(self, context: Context, executor_kind: Callable[..., Executor]) -> None:
        self.context = context
        self.bus: LocalBus = enable_local_bus(context)
        self.executor = executor_kind(context=context)
        self.nodes: list[Any] = []

    def node(self, name: str) -> SoftinductNode:
        node = SoftinductNode(name, [], context=self.context)
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def plain_node(self, name: str) -> Any:
        node = rclpy.create_node(name, context=self.context)
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def spin_until(self, done: Callable[[], bool], timeout_s: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout_s
        while not done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
        return done()

    def close(self) -> None:
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()


@pytest.fixture(params=list(EXECUTORS))
def graph(request: pytest.FixtureRequest, ros_context: Context) -> Iterator[_Graph]:
    built = _Graph(ros_context, EXECUTORS[request.param])
    try:
        yield built
    finally:
        built.close()


def _dds_subscriptions(node: Any, topic: str) -> int:
    return sum(info.node_name == node.get_name() for info in node.get_subscriptions_info_by_topic(topic))


class _SpyPublish:
    """Counts the DDS writes of a wrapped publisher (and still performs them)."""

    def __init__(self, publisher: LocalPublisher) -> None:
        self.writes = 0
        self._dds = publisher.dds
        publisher.dds = self  # type: ignore[assignment]

    def publish(self, msg: Any) -> None:
        self.writes += 1
        self._dds.publish(msg)

    def get_subscription_count(self) -> int:
        return self._dds.get_subscription_count()


def test_an_in_process_subscriber_gets_the_message_object_within_publish(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    received: list[Any] = []
    listener = graph.node("listener")
    subscription = listener.create_subscription(Int32, "/numbers", received.append, 10)
    assert isinstance(publisher, LocalPublisher) and isinstance(subscription, LocalSubscription)
    msg = Int32(data=7)
    publisher.publish(msg)
    assert received == [msg] and received[0] is msg
    assert _dds_subscriptions(listener, "/numbers") == 0
    assert publisher.get_subscription_count() == 1


def test_dds_is_written_only_while_a_subscriber_outside_the_bus_is_matched(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    spy = _SpyPublish(publisher)
    graph.node("listener").create_subscription(Int32, "/numbers", lambda _m: None, 10)
    publisher.publish(Int32(data=1))
    assert spy.writes == 0
    outside: list[int] = []
    graph.plain_node("outside").create_subscription(Int32, "/numbers", lambda m: outside.append(m.data), 10)
    assert graph.spin_until(lambda: publisher.dds.get_subscription_count() == 1)
    for value in range(2, 6):
        publisher.publish(Int32(data=value))
    assert graph.spin_until(lambda: len(outside) == 4), outside
    assert outside == [2, 3, 4, 5] and spy.writes == 4


def test_a_publish_from_another_thread_runs_the_callback_on_the_executor_thread_in_order(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 100)
    received: list[tuple[int, int]] = []
    graph.node("listener").create_subscription(
        Int32, "/numbers", lambda m: received.append((m.data, threading.get_ident())), 100)
    sender = threading.Thread(target=lambda: [publisher.publish(Int32(data=i)) for i in range(50)])
    sender.start()
    sender.join(timeout=10.0)
    assert received == [] or all(ident == threading.get_ident() for _, ident in received)
    assert graph.spin_until(lambda: len(received) == 50)
    assert [value for value, _ in received] == list(range(50))
    assert {ident for _, ident in received} == {threading.get_ident()}


def test_a_full_queue_keeps_the_newest_messages_and_counts_the_dropped(graph: _Graph) -> None:
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 5)
    received: list[int] = []
    subscription = graph.node("listener").create_subscription(Int32, "/numbers", lambda m: received.append(m.data), 5)
    for value in range(20):  # not bound yet: every publish is queued, as from a foreign thread
        publisher.publish(Int32(data=value))
    graph.bus.bind(graph.executor)
    assert graph.spin_until(lambda: len(received) == 5)
    assert received == [15, 16, 17, 18, 19]
    assert subscription.dropped == 15 and subscription.delivered == 5


def test_a_subscription_made_before_its_publisher_moves_from_dds_to_the_bus(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    received: list[int] = []
    listener = graph.node("listener")
    listener.create_subscription(Int32, "/numbers", lambda m: received.append(m.data), 10)
    assert _dds_subscriptions(listener, "/numbers") == 1
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    assert _dds_subscriptions(listener, "/numbers") == 0
    publisher.publish(Int32(data=3))
    assert received == [3]


def test_a_callback_publishing_to_its_own_topic_is_queued_not_recursive(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    node = graph.node("echo")
    publisher = node.create_publisher(Int32, "/countdown", 10)
    depth = [0]
    seen: list[tuple[int, int]] = []

    def on_number(msg: Int32) -> None:
        depth[0] += 1
        seen.append((msg.data, depth[0]))
        if msg.data > 0:
            publisher.publish(Int32(data=msg.data - 1))
        depth[0] -= 1

    node.create_subscription(Int32, "/countdown", on_number, 10)
    publisher.publish(Int32(data=3))
    assert graph.spin_until(lambda: len(seen) == 4)
    assert seen == [(3, 1), (2, 1), (1, 1), (0, 1)]


def test_a_transient_local_subscription_stays_on_dds(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    graph.node("talker").create_publisher(Int32, "/numbers", 10)
    latched = graph.node("listener").create_subscription(
        Int32, "/numbers", lambda _m: None, QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert not isinstance(latched, LocalSubscription)


def test_serialized_bytes_reach_in_process_subscribers_as_messages(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("player").create_publisher(String, "/text", 10)
    received: list[str] = []
    graph.node("listener").create_subscription(String, "/text", lambda m: received.append(m.data), 10)
    publisher.publish(serialize_message(String(data="replayed")))
    assert received == ["replayed"]


def test_a_raw_subscriber_gets_the_cdr_bytes_serialised_once_for_all_raw_subscribers(
        graph: _Graph, monkeypatch: pytest.MonkeyPatch) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(String, "/text", 10)
    spy = _SpyPublish(publisher)
    raw_a: list[bytes] = []
    raw_b: list[bytes] = []
    objects: list[Any] = []
    graph.node("recorder_a").create_subscription(String, "/text", raw_a.append, 10, raw=True)
    graph.node("recorder_b").create_subscription(String, "/text", raw_b.append, 10, raw=True)
    listener = graph.node("listener")
    listener.create_subscription(String, "/text", objects.append, 10)
    calls: list[Any] = []
    real = publisher._serialize
    monkeypatch.setattr(publisher, "_serialize", lambda m: calls.append(m) or real(m))
    msg = String(data="recorded")
    publisher.publish(msg)
    assert raw_a == raw_b == [serialize_message(msg)] and raw_a[0] is raw_b[0]
    assert objects == [msg] and objects[0] is msg
    assert calls == [msg] and spy.writes == 0
    assert _dds_subscriptions(listener, "/text") == 0


def test_a_publish_reaches_the_other_subscribers_before_the_raw_ones(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(String, "/text", 10)
    order: list[str] = []
    graph.node("recorder").create_subscription(String, "/text", lambda _d: order.append("raw"), 10, raw=True)
    graph.node("listener").create_subscription(String, "/text", lambda _m: order.append("message"), 10)
    publisher.publish(String(data="x"))
    assert order == ["message", "raw"]


def test_serialized_bytes_reach_raw_subscribers_as_they_are(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("player").create_publisher(String, "/text", 10)
    raw: list[bytes] = []
    graph.node("recorder").create_subscription(String, "/text", raw.append, 10, raw=True)
    data = serialize_message(String(data="replayed"))
    publisher.publish(data)
    assert raw == [data] and raw[0] is data


def test_a_raw_subscription_made_before_its_publisher_moves_to_the_bus_and_stays_raw(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    raw: list[bytes] = []
    recorder = graph.node("recorder")
    recorder.create_subscription(String, "/text", raw.append, 10, raw=True)
    assert _dds_subscriptions(recorder, "/text") == 1
    publisher = graph.node("talker").create_publisher(String, "/text", 10)
    assert _dds_subscriptions(recorder, "/text") == 0
    publisher.publish(String(data="late"))
    assert raw == [serialize_message(String(data="late"))]


def test_a_destroyed_node_and_a_destroyed_subscription_get_nothing_more(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    first: list[int] = []
    second: list[int] = []
    gone = graph.node("gone")
    gone.create_subscription(Int32, "/numbers", lambda m: first.append(m.data), 10)
    stays = graph.node("stays")
    subscription = stays.create_subscription(Int32, "/numbers", lambda m: second.append(m.data), 10)
    publisher.publish(Int32(data=1))
    graph.executor.remove_node(gone)
    graph.nodes.remove(gone)
    gone.destroy_node()
    publisher.publish(Int32(data=2))
    assert stays.destroy_subscription(subscription)
    publisher.publish(Int32(data=3))
    assert first == [1] and second == [1, 2]


def test_without_a_bus_publishers_and_subscriptions_are_rclpys(ros_context: Context) -> None:
    node = SoftinductNode("plain", [], context=ros_context)
    try:
        assert not isinstance(node.create_publisher(Int32, "/numbers", 10), LocalPublisher)
        assert not isinstance(node.create_subscription(Int32, "/numbers", lambda _m: None, 10), LocalSubscription)
    finally:
        node.destroy_node()


def test_a_queued_callback_that_raises_is_reraised_on_the_spinning_thread_and_delivery_goes_on(
        graph: _Graph) -> None:
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    received: list[int] = []

    def on_number(msg: Int32) -> None:
        if msg.data == 1:
            raise ValueError("bad number 1")
        received.append(msg.data)

    graph.node("listener").create_subscription(Int32, "/numbers", on_number, 10)
    publisher.publish(Int32(data=1))  # not bound: queued, delivered by a task
    graph.bus.bind(graph.executor)
    graph.spin_until(lambda: False, timeout_s=0.3)
    with pytest.raises(ValueError, match="bad number 1"):
        graph.bus.raise_failure()
    graph.bus.raise_failure()  # raised once
    publisher.publish(Int32(data=2))
    sender = threading.Thread(target=lambda: publisher.publish(Int32(data=3)))
    sender.start()
    sender.join(timeout=10.0)
    assert graph.spin_until(lambda: received == [2, 3]), received


def test_a_destroyed_dds_subscription_is_not_brought_back_by_a_later_publisher(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    received: list[int] = []
    listener = graph.node("listener")
    subscription = listener.create_subscription(Int32, "/numbers", lambda m: received.append(m.data), 10)
    assert listener.destroy_subscription(subscription)
    publisher = graph.node("talker").create_publisher(Int32, "/numbers", 10)
    publisher.publish(Int32(data=1))
    assert received == [] and publisher.get_subscription_count() == 0


def test_a_subscription_after_its_publisher_was_destroyed_uses_dds(graph: _Graph) -> None:
    graph.bus.bind(graph.executor)
    talker = graph.node("talker")
    assert talker.destroy_publisher(talker.create_publisher(Int32, "/numbers", 10))
    assert not isinstance(graph.node("listener").create_subscription(Int32, "/numbers", lambda _m: None, 10),
                          LocalSubscription)
