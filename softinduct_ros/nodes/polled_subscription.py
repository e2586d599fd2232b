"""A DDS subscription that no executor serves: its owner takes what arrived, when it chooses.

An executor wakes its thread and runs a callback per message; for a node that only stores what
it receives (the recorder, serialized messages) or only samples the newest value
(:mod:`softinduct_ros.nodes.sampled_input`, message objects) that per-message wake-up is most
of its cost. Measured on this 2-core
VM, one process receiving 2,500 small messages/s from another (``InductanceArray``, Fast DDS):
EventsExecutor with a callback per message 0.32-0.34 core (128-135 us per message), the same
subscription read every 10 ms with :meth:`PolledSubscription.take_all` 0.10-0.11 core (37-41 us per
message, the DDS receive thread included). Each message comes with its rmw receive time
(``MessageInfo.received_timestamp``), so nothing of the timing is lost to the batching.

The subscription belongs to the node (``ros2 node info`` lists it) but is not in the node's
subscription list, so no executor the node is added to takes from it.
"""

from __future__ import annotations

from typing import Any

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.type_support import check_is_valid_msg_type

__all__ = ["PolledSubscription"]


class PolledSubscription:
    """A subscription of ``node`` to ``topic`` read by :meth:`take_all` (see the module); ``raw``:
    messages come as serialized CDR, else as message objects."""

    def __init__(self, node: Node, msg_class: type, topic: str, qos: QoSProfile, raw: bool = True) -> None:
        self.topic = topic
        self._msg_class = msg_class
        self._raw = raw
        check_is_valid_msg_type(msg_class)  # loads the type support, as Node.create_subscription does
        with node.handle:
            self._handle: Any = _rclpy.Subscription(node.handle, msg_class, topic, qos.get_c_qos_profile())

    def take_all(self, limit: int) -> list[tuple[Any, int]]:
        """Up to ``limit`` messages that arrived since the last call, oldest first, each as
        ``(message, rmw receive time in ns since the epoch, 0 where unknown)``."""
        taken: list[tuple[Any, int]] = []
        with self._handle:
            while len(taken) < limit:
                result = self._handle.take_message(self._msg_class, self._raw)
                if result is None:
                    break
                data, info = result
                taken.append((data, int(info.get("received_timestamp") or 0)))
        return taken

    def destroy(self) -> None:
        """Release the DDS reader (the node outlives it)."""
        self._handle.destroy_when_not_in_use()
