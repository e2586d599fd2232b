"""A side input that a node only samples: the newest message, taken when the node needs it.

The controller uses the latest actuator lengths and pressures at each cycle and the joint
estimator the latest pressure at each scan; a callback per message only overwrites the previous
one. In a process of its own such a node now reads the newest sample when it needs it
(:class:`~softinduct_ros.nodes.polled_subscription.PolledSubscription` with a keep-last depth of
one): no executor wake-up per message, which on this 2-core VM costs ~90 us (docs/performance.md,
run T). With in-process delivery (a composed process) the input stays a callback: there it is a
function call.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile

from softinduct_ros.nodes.polled_subscription import PolledSubscription

__all__ = ["SampledInput"]

#: ``on_sample(message, delay_s)``: ``delay_s`` = how long ago it arrived (0 for a callback).
SampleHandler = Callable[[Any, float], None]


class SampledInput:
    """``topic`` for ``node``: ``on_sample`` gets the newest message at :meth:`refresh` (own process)
    or each message as it comes (in-process delivery, where :meth:`refresh` does nothing)."""

    def __init__(self, node: Node, msg_type: type, topic: str, qos: QoSProfile, on_sample: SampleHandler) -> None:
        self._on_sample = on_sample
        self._polled: PolledSubscription | None = None
        if getattr(node, "_local_bus", None) is not None:
            node.create_subscription(msg_type, topic, lambda msg: on_sample(msg, 0.0), qos)
            return
        newest = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=qos.reliability,
                            durability=qos.durability)
        self._polled = PolledSubscription(node, msg_type, topic, newest, raw=False)

    def refresh(self) -> None:
        """Hand the newest message since the last refresh, if any, to ``on_sample``."""
        if self._polled is None:
            return
        taken = self._polled.take_all(limit=1_000)
        if taken:
            msg, received_ns = taken[-1]
            self._on_sample(msg, max(0.0, (time.time_ns() - received_ns) * 1e-9) if received_ns else 0.0)

    def destroy(self) -> None:
        """Release the DDS reader of a sampled input (idempotent)."""
        if self._polled is not None:
            self._polled.destroy()
            self._polled = None
