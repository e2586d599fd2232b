"""Common base of softinduct nodes: declared parameters, ``/diagnostics``, stamp checks, clean close."""

from __future__ import annotations

import traceback
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from softinduct_ros.control.freshness import FreshnessConfig, StampGate, StampVerdict, stamp_age_s
from softinduct_ros.nodes.diagnostics import (
    DIAGNOSTICS_QOS,
    Level,
    make_array,
    make_status,
)
from softinduct_ros.nodes.intra_process import LocalPublisher, LocalSubscription, bus_for
from softinduct_ros.nodes.parameters import Consistency, ParameterSpec, ParameterTable
from softinduct_ros.nodes.periodic import PeriodicTask, start_periodic
from softinduct_ros.nodes.runtime import StopRequest
from softinduct_ros.nodes.sampled_input import SampledInput

__all__ = ["STAMP_PARAMETERS", "SoftinductNode"]

#: Header-stamp freshness limits of a node that consumes stamped data (add them to its PARAMETERS).
STAMP_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("max_stamp_age_s", float, 0.5, "reject input whose header.stamp is older than this by the "
                  "node clock (0: no age check; a replayed bag needs the player's /clock and use_sim_time)",
                  "s", min_value=0.0, max_value=3600.0),
    ParameterSpec("max_future_stamp_s", float, 0.05, "reject input whose header.stamp is more than this "
                  "ahead of the node clock (0: no future check)", "s", min_value=0.0, max_value=3600.0),
)
_STAMP_NAMES = frozenset(spec.name for spec in STAMP_PARAMETERS)
_NS_PER_S = 1_000_000_000


class SoftinductNode(Node):
    """A node with a :class:`ParameterTable`, a ``/diagnostics`` publisher and a ``close`` hook.

    Subclasses pass their parameter specs, read values through ``self.params[name]``, override
    :meth:`on_parameters_changed` to apply accepted runtime updates, and :meth:`close` to put
    hardware in a safe state before the context goes away. A node that declares
    :data:`STAMP_PARAMETERS` judges input stamps with :meth:`admit_stamp` and reports the
    rejections with :meth:`stamp_status`; without them every stamp is admitted.

    On a context with a :class:`~softinduct_ros.nodes.intra_process.LocalBus` (the composed
    executable), its publishers and subscriptions deliver in-process without DDS where they can.
    """

    def __init__(
        self,
        node_name: str,
        specs: Iterable[ParameterSpec],
        consistency: Sequence[Consistency] = (),
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        self._clock_handle = self.get_clock().handle
        self._local_bus = bus_for(self.context)
        self._sampled_inputs: list[SampledInput] = []
        self.stop_request: StopRequest | None = None
        self.params = ParameterTable(self, specs, consistency, on_change=self._parameters_changed)
        self._stamp_gate = StampGate(self._freshness())
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)

    def create_publisher(self, msg_type: Any, topic: str, qos_profile: QoSProfile | int,
                         **kwargs: Any) -> Publisher | LocalPublisher:
        """rclpy's publisher, wrapped for in-process delivery when the context has a bus."""
        publisher = super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        bus = getattr(self, "_local_bus", None)  # rclpy's own publishers are made before it is set
        return publisher if bus is None else bus.advertise(self, publisher, msg_type)

    def create_subscription(self, msg_type: Any, topic: str, callback: Any, qos_profile: QoSProfile | int,
                            **kwargs: Any) -> Subscription | LocalSubscription:
        """rclpy's subscription, or an in-process one on a bus topic that has an in-process publisher."""
        bus = getattr(self, "_local_bus", None)
        if bus is None:
            return super().create_subscription(msg_type, topic, callback, qos_profile, **kwargs)
        qos = qos_profile if isinstance(qos_profile, QoSProfile) else QoSProfile(depth=qos_profile)
        return bus.subscribe(self, msg_type, self.resolve_topic_name(topic), callback, qos,
                             lambda: super(SoftinductNode, self).create_subscription(
                                 msg_type, topic, callback, qos_profile, **kwargs),
                             raw=kwargs.get("raw", False))

    def destroy_subscription(self, subscription: Subscription | LocalSubscription) -> bool:
        """Destroy a DDS subscription or stop an in-process one (and drop it from the bus)."""
        bus = getattr(self, "_local_bus", None)
        if bus is not None:
            bus.unsubscribe(subscription)
        if isinstance(subscription, LocalSubscription):
            return True
        return super().destroy_subscription(subscription)

    def destroy_publisher(self, publisher: Publisher | LocalPublisher) -> bool:
        """Destroy the publisher (the DDS one inside a wrapped publisher, after leaving the bus)."""
        if isinstance(publisher, LocalPublisher):
            assert self._local_bus is not None
            self._local_bus.retract(publisher)
            publisher = publisher.dds
        return super().destroy_publisher(publisher)

    def sample_input(self, msg_type: Any, topic: str, qos: QoSProfile,
                     on_sample: Callable[[Any, float], None]) -> SampledInput:
        """A side input this node only samples (:class:`~softinduct_ros.nodes.sampled_input.SampledInput`:
        call its ``refresh()`` where the newest value is needed); released with the node."""
        sampled = SampledInput(self, msg_type, topic, qos, on_sample)
        self._sampled_inputs.append(sampled)
        return sampled

    def destroy_node(self) -> None:
        """Leave the bus (no more in-process deliveries to this node), release the sampled inputs,
        then destroy the node."""
        if getattr(self, "_local_bus", None) is not None:
            self._local_bus.forget_node(self)
        for sampled in getattr(self, "_sampled_inputs", ()):
            sampled.destroy()
        super().destroy_node()

    def on_parameters_changed(self, names: set[str]) -> None:
        """Apply accepted runtime parameter updates (default: nothing to do)."""

    def _parameters_changed(self, names: set[str]) -> None:
        if names & _STAMP_NAMES:
            self._stamp_gate.configure(self._freshness())
        self.on_parameters_changed(names)

    def _freshness(self) -> FreshnessConfig:
        if not _STAMP_NAMES <= set(self.params.specs):
            return FreshnessConfig(max_age_s=0.0, max_future_s=0.0)
        return FreshnessConfig(self.params["max_stamp_age_s"], self.params["max_future_stamp_s"])

    def clock_now_ns(self) -> int:
        """The node clock's time, ns: ``get_clock().now().nanoseconds`` (the same rcl call, under the
        clock's lock) without building an ``rclpy.time.Time``, which cost more than the call itself:
        about 5 % of a composed graph's thread at 1 kHz (docs/performance.md, run Y)."""
        handle = self._clock_handle
        with handle:
            return handle.get_now().nanoseconds

    def stamp_clock_ns(self) -> int:
        """The clock input stamps are judged against, ns: the node clock (ROS time, so ``/clock``
        under ``use_sim_time``). A node publishing its own simulated time overrides this."""
        return self.clock_now_ns()

    def admit_stamp(self, stamp: Time, what: str) -> bool:
        """True when ``stamp`` is fresh (see :mod:`softinduct_ros.control.freshness`); else the
        rejection is counted for :meth:`stamp_status`, logged (WARN, throttled) and False returned."""
        stamp_ns, now_ns = stamp.sec * _NS_PER_S + stamp.nanosec, self.stamp_clock_ns()
        verdict = self._stamp_gate.admit(stamp_ns, now_ns)
        if verdict is StampVerdict.FRESH:
            return True
        config = self._stamp_gate.config
        self.get_logger().warning(
            f"rejected {what}: header stamp {verdict.value} (age {stamp_age_s(stamp_ns, now_ns):.3f} s; "
            f"max_stamp_age_s {config.max_age_s} s, max_future_stamp_s {config.max_future_s} s)",
            throttle_duration_sec=2.0)
        return False

    def stamp_status(self) -> DiagnosticStatus:
        """The ``stamps`` status: rejections per reason since the last call (WARN when any)."""
        counts, worst_age_s = self._stamp_gate.take_counts()
        rejected = sum(counts.values())
        config = self._stamp_gate.config
        message = "ok" if not rejected else "rejected by header stamp: " + ", ".join(
            f"{reason} {n}" for reason, n in counts.items() if n)
        return self.status("stamps", Level.WARN if rejected else Level.OK, message, rejected=rejected,
                           **{f"rejected_{reason}": n for reason, n in counts.items()},
                           worst_rejected_age_s=worst_age_s, max_stamp_age_s=config.max_age_s,
                           max_future_stamp_s=config.max_future_s)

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

    def start_periodic_work(self, name: str, period_s: float, work: Callable[[], None]) -> PeriodicTask:
        """``work`` every ``period_s`` (:func:`~softinduct_ros.nodes.periodic.start_periodic`). If it
        raises, it is not called again, the error is logged with its traceback and the process ends
        with exit code 1 after every node's ``close()`` (valves vented): fail-stop, never a graph
        that runs on without its reader or plant."""
        return start_periodic(self.context, name, period_s, work, lambda err: self._periodic_failed(name, err))

    def _periodic_failed(self, name: str, err: Exception) -> None:
        trace = "".join(traceback.format_exception(err)).rstrip()
        self.get_logger().error(f"periodic work {name!r} failed: {type(err).__name__}: {err}; "
                                f"stopping the process\n{trace}")
        self.request_stop(1)

    def close(self) -> None:
        """Called once before the node is destroyed, while it can still publish."""
