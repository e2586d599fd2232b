"""Building ``/diagnostics`` messages (diagnostic_msgs/DiagnosticArray) from core status values.

diagnostic_updater is not available from PyPI, so nodes publish DiagnosticArray directly: one
status per component, named ``<node>: <component>``, with key/value pairs carrying figures.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

__all__ = ["DIAGNOSTICS_QOS", "Level", "make_array", "make_status"]

DIAGNOSTICS_QOS = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)


class Level(enum.IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


def _format(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def make_status(
    node: Node, component: str, level: Level, message: str, values: Mapping[str, Any] | None = None
) -> DiagnosticStatus:
    """One status named ``<node>: <component>`` with ``values`` as key/value pairs."""
    return DiagnosticStatus(
        level=bytes([int(level)]),
        name=f"{node.get_name()}: {component}",
        message=message,
        hardware_id=node.get_fully_qualified_name(),
        values=[KeyValue(key=str(k), value=_format(v)) for k, v in (values or {}).items()],
    )


def make_array(node: Node, statuses: list[DiagnosticStatus]) -> DiagnosticArray:
    """A DiagnosticArray stamped now with the node's clock."""
    array = DiagnosticArray(status=statuses)
    array.header.stamp = node.get_clock().now().to_msg()
    return array
