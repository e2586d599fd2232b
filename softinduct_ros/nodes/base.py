"""Common base of softinduct nodes: declared parameters, ``/diagnostics``, clean close."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node

from softinduct_ros.nodes.diagnostics import (
    DIAGNOSTICS_QOS,
    Level,
    make_array,
    make_status,
)
from softinduct_ros.nodes.parameters import Consistency, ParameterSpec, ParameterTable
from softinduct_ros.nodes.runtime import StopRequest

__all__ = ["SoftinductNode"]


class SoftinductNode(Node):
    """A node with a :class:`ParameterTable`, a ``/diagnostics`` publisher and a ``close`` hook.

    Subclasses pass their parameter specs, read values through ``self.params[name]``, override
    :meth:`on_parameters_changed` to apply accepted runtime updates, and :meth:`close` to put
    hardware in a safe state before the context goes away.
    """

    def __init__(
        self,
        node_name: str,
        specs: Iterable[ParameterSpec],
        consistency: Sequence[Consistency] = (),
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        self.stop_request: StopRequest | None = None
        self.params = ParameterTable(self, specs, consistency, on_change=self.on_parameters_changed)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)

    def on_parameters_changed(self, names: set[str]) -> None:
        """Apply accepted runtime parameter updates (default: nothing to do)."""

    def publish_diagnostics(self, statuses: list[DiagnosticStatus]) -> None:
        """Publish ``statuses`` as one DiagnosticArray."""
        self._diagnostics_pub.publish(make_array(self, statuses))

    def status(self, component: str, level: Level, message: str, **values: Any) -> DiagnosticStatus:
        """Shorthand for :func:`make_status` on this node."""
        return make_status(self, component, level, message, values)

    def request_stop(self, exit_code: int = 0) -> None:
        """End the process this node runs in (no-op when composed without a runtime)."""
        if self.stop_request is not None:
            self.stop_request.request(exit_code)

    def close(self) -> None:
        """Called once before the node is destroyed, while it can still publish."""
