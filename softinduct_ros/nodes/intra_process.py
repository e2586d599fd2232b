"""In-process delivery between the nodes of one composed process.

rclpy has no intra-process communication: a message between two nodes of one process is
serialised, handed to DDS, taken back and deserialised, and every hop costs an executor
dispatch. At 1 kHz that is most of the composed chain's time (docs/performance.md). A
:class:`LocalBus` attached to the process's context short-cuts those hops, in the spirit of
rclcpp's intra-process manager:

- A publisher created by a :class:`~softinduct_ros.nodes.base.SoftinductNode` on a bus
  context is a :class:`LocalPublisher`. ``publish`` hands the message object itself to the
  process's own subscribers of that topic, and writes it to DDS only when a subscriber outside
  the process is matched (a recorder, a plant in another process, ``ros2 topic echo``).
- A subscription (volatile durability) to a topic that an in-process publisher of the same type
  serves is a :class:`LocalSubscription` and has no DDS reader: its node hears that topic from
  the in-process publishers only. A raw subscription (the recorder's) gets the message's CDR
  bytes, serialised once per publish for all raw subscribers of the topic, after the other
  subscribers (:mod:`softinduct_ros.nodes.msg_encoder`, about half rclpy's
  ``serialize_message`` cost). A subscription made before its publisher exists starts on DDS
  and moves to the bus when the publisher appears.
- Delivery: a publish on the thread that spins the executor calls the subscriber's callback at
  once (the chain calibration -> estimator -> controller -> pneumatics runs in one callback);
  a publish from any other thread (the reader's acquisition thread, the plant's integration
  thread) queues the message (keep-last, the subscription's QoS depth) and schedules one drain
  on the executor with ``create_task``, so callbacks still run only on the executor thread.
  A callback that publishes to its own topic is queued too (no recursion).

Ownership: a published message belongs to its subscribers; a publisher must not modify it
afterwards (build a new message per publish). Only single-threaded executors
(``SingleThreadedExecutor``, ``EventsExecutor``) may be bound; QoS between in-process nodes is
not negotiated (every in-process subscriber receives every message, in order).
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.subscription import Subscription

from softinduct_ros.nodes.msg_encoder import serializer_for
from softinduct_ros.nodes.per_context import PerContext

__all__ = ["LocalBus", "LocalPublisher", "LocalSubscription", "bus_for", "enable_local_bus"]

#: Queue length of a subscription whose QoS keeps all messages (history KEEP_ALL).
_KEEP_ALL_DEPTH = 1000


def enable_local_bus(context: Context) -> LocalBus:
    """The bus of ``context``, created on first use; nodes made afterwards on it use it."""
    return _BUSES.enable(context)


def bus_for(context: Context) -> LocalBus | None:
    """The bus attached to ``context``, or None (plain DDS for every topic)."""
    return _BUSES.get(context)


def _depth(qos: QoSProfile) -> int:
    return _KEEP_ALL_DEPTH if qos.history is HistoryPolicy.KEEP_ALL else max(1, qos.depth)


class LocalSubscription:
    """An in-process subscriber: its callback, queue for cross-thread messages, and counters."""

    def __init__(self, bus: LocalBus, node: Node, msg_type: type, topic: str,
                 callback: Callable[[Any], None], depth: int, raw: bool = False) -> None:
        self.node, self.msg_type, self.topic_name, self.callback = node, msg_type, topic, callback
        #: the callback takes the serialised message (``create_subscription(..., raw=True)``)
        self.raw = raw
        self._bus = bus
        self._queue: deque[Any] = deque(maxlen=depth)
        self._lock = threading.Lock()
        self._drain_scheduled = False
        self._running = False
        self.delivered = 0
        self.dropped = 0

    def deliver(self, msg: Any, on_executor_thread: bool) -> None:
        """Call the callback now (executor thread, not re-entrant) or queue and schedule a drain."""
        if on_executor_thread and not self._running:
            self._call(msg)
            return
        with self._lock:
            if len(self._queue) == self._queue.maxlen:
                self.dropped += 1
            self._queue.append(msg)
            if self._drain_scheduled:
                return
            self._drain_scheduled = True
        self._bus.schedule(self.drain)

    def drain(self) -> None:
        """Deliver every queued message (an executor task). A callback's exception is handed to
        the bus (:meth:`LocalBus.raise_failure`), never out of the task: EventsExecutor crashes
        the process on a task that raises."""
        try:
            while True:
                with self._lock:
                    if not self._queue:
                        self._drain_scheduled = False
                        return
                    msg = self._queue.popleft()
                self._call(msg)
        except Exception as err:  # noqa: BLE001 - re-raised on the spinning thread by raise_failure
            with self._lock:
                self._drain_scheduled = False
            self._bus.fail(err)

    def _call(self, msg: Any) -> None:
        self._running = True
        try:
            self.callback(msg)
        finally:
            self._running = False
        self.delivered += 1


class LocalPublisher:
    """Wraps an rclpy publisher: in-process subscribers first, DDS when someone outside listens."""

    def __init__(self, bus: LocalBus, node: Node, publisher: Publisher, msg_type: type) -> None:
        self.dds = publisher
        self.node = node
        self._bus = bus
        self.msg_type = msg_type
        self._topic = bus.topic(publisher.topic_name)
        self._serialize = serializer_for(msg_type)
        # rclpy's get_subscription_count() without its Python-level handle guard, once per publish
        self._dds_subscriptions = publisher.handle.get_subscription_count

    def publish(self, msg: Any) -> None:
        """Deliver ``msg`` (which the caller must not modify afterwards) to every subscriber.

        Serialised bytes (the player's) go to DDS and to raw subscribers as they are and are
        deserialised for the other in-process subscribers; a message object is serialised once
        for the raw subscribers."""
        if self._dds_subscriptions():
            self.dds.publish(msg)
        subscribers = self._topic.subscribers
        if not subscribers:
            return
        data = msg if isinstance(msg, bytes) else None
        if data is not None and not all(s.raw for s in subscribers):
            msg = deserialize_message(data, self.msg_type)
        on_executor_thread = threading.get_ident() == self._bus.executor_thread
        for subscriber in subscribers:
            if subscriber.raw:
                if data is None:
                    data = self._serialize(msg)
                subscriber.deliver(data, on_executor_thread)
            else:
                subscriber.deliver(msg, on_executor_thread)

    def get_subscription_count(self) -> int:
        """Matched DDS subscriptions plus in-process ones."""
        return self.dds.get_subscription_count() + len(self._topic.subscribers)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.dds, name)


class _Waiting(NamedTuple):
    """A DDS subscription that moves to the bus when an in-process publisher of its type appears."""

    node: Node
    msg_type: type
    callback: Callable[[Any], None]
    qos: QoSProfile
    handle: Subscription
    raw: bool


@dataclass
class _Topic:
    """What the bus knows of one fully qualified topic name."""

    #: in-process publishers: (node, msg_type), one entry per publisher
    publishers: list[tuple[Node, type]] = field(default_factory=list)
    subscribers: tuple[LocalSubscription, ...] = ()
    #: DDS subscriptions made before an in-process publisher appeared
    waiting: list[_Waiting] = field(default_factory=list)


class LocalBus:
    """The in-process topic table of one context (see the module docstring)."""

    def __init__(self) -> None:
        self._topics: dict[str, _Topic] = {}
        self._lock = threading.Lock()
        self._executor: Executor | None = None
        self._pending: list[Callable[[], None]] = []
        self._failure: Exception | None = None
        self.executor_thread: int | None = None

    def topic(self, name: str) -> _Topic:
        """The entry of the fully qualified topic ``name``."""
        with self._lock:
            return self._topics.setdefault(name, _Topic())

    def bind(self, executor: Executor) -> None:
        """Deliver through ``executor``, spun by the calling thread (call before spinning)."""
        with self._lock:
            self._executor, self.executor_thread = executor, threading.get_ident()
            pending, self._pending = self._pending, []
        for drain in pending:
            executor.create_task(drain)

    def fail(self, err: Exception) -> None:
        """Keep the first exception a queued delivery's callback raised."""
        if self._failure is None:
            self._failure = err

    def raise_failure(self) -> None:
        """Raise the exception a queued delivery's callback raised, as a failed DDS callback would
        (call on the spinning thread after each spin)."""
        if self._failure is not None:
            err, self._failure = self._failure, None
            raise err

    def schedule(self, drain: Callable[[], None]) -> None:
        """Run ``drain`` on the executor thread (queued until :meth:`bind`)."""
        with self._lock:
            executor = self._executor
            if executor is None:
                self._pending.append(drain)
                return
        executor.create_task(drain)

    def advertise(self, node: Node, publisher: Publisher, msg_type: type) -> LocalPublisher:
        """Wrap ``publisher``; DDS subscriptions already waiting for this topic move to the bus."""
        entry = self.topic(publisher.topic_name)
        entry.publishers.append((node, msg_type))
        for waiting in [w for w in entry.waiting if w.msg_type is msg_type]:
            entry.waiting.remove(waiting)
            waiting.node.destroy_subscription(waiting.handle)
            self._add_subscriber(entry, LocalSubscription(self, waiting.node, msg_type, publisher.topic_name,
                                                          waiting.callback, _depth(waiting.qos), waiting.raw))
        return LocalPublisher(self, node, publisher, msg_type)

    def subscribe(self, node: Node, msg_type: type, topic: str, callback: Callable[[Any], None],
                  qos: QoSProfile, make_dds: Callable[[], Subscription],
                  raw: bool = False) -> LocalSubscription | Subscription:
        """An in-process subscriber when an in-process publisher of ``msg_type`` serves ``topic``
        (fully qualified); else the DDS subscription ``make_dds()`` (moved to the bus later if a
        publisher appears), or always DDS for a transient-local subscription. ``raw``: the
        callback takes the serialised message."""
        entry = self.topic(topic)
        if qos.durability is DurabilityPolicy.TRANSIENT_LOCAL:
            return make_dds()
        if any(kind is msg_type for _, kind in entry.publishers):
            local = LocalSubscription(self, node, msg_type, topic, callback, _depth(qos), raw)
            self._add_subscriber(entry, local)
            return local
        handle = make_dds()
        entry.waiting.append(_Waiting(node, msg_type, callback, qos, handle, raw))
        return handle

    def unsubscribe(self, subscription: LocalSubscription | Subscription) -> None:
        """Stop delivering to ``subscription``, or forget a DDS one waiting for a publisher (it is
        being destroyed: a later in-process publisher must not bring it back)."""
        with self._lock:
            for entry in self._topics.values():
                entry.subscribers = tuple(s for s in entry.subscribers if s is not subscription)
                entry.waiting = [w for w in entry.waiting if w.handle is not subscription]

    def retract(self, publisher: LocalPublisher) -> None:
        """Forget ``publisher`` (being destroyed): later subscriptions to a topic it alone served use
        DDS; in-process subscribers already made stay on the bus."""
        entry = self.topic(publisher.topic_name)
        with self._lock:
            entry.publishers.remove((publisher.node, publisher.msg_type))

    def forget_node(self, node: Node) -> None:
        """Drop every subscriber, waiting subscription and publisher of ``node`` (it is being destroyed)."""
        with self._lock:
            for entry in self._topics.values():
                entry.subscribers = tuple(s for s in entry.subscribers if s.node is not node)
                entry.waiting = [w for w in entry.waiting if w.node is not node]
                entry.publishers = [p for p in entry.publishers if p[0] is not node]

    def _add_subscriber(self, entry: _Topic, subscriber: LocalSubscription) -> None:
        """Add ``subscriber``; raw ones (recorders) come after the others, so a publish reaches the
        next node of the chain before it is recorded."""
        with self._lock:
            entry.subscribers = tuple(sorted((*entry.subscribers, subscriber), key=lambda s: s.raw))


_BUSES: PerContext[LocalBus] = PerContext(LocalBus)
