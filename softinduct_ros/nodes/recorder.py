"""``recorder`` node: record topics as serialized CDR into a rosbag2 MCAP bag (like ``ros2 bag record``).

Selection: every topic when ``topics`` and ``regex`` are both empty, else the listed topics plus
those matching ``regex``; minus those matching ``exclude_regex``. Topics that appear later are
picked up by a discovery timer (every ``discovery_period_s``). Subscriptions are ``raw=True``
(no deserialisation) with QoS matched to the publishers: reliable only where every publisher
offers reliable, transient-local likewise; the publishers' offered QoS goes into the bag as
rosbag2 YAML.

Reading (``take_period_s``): every ``take_period_s`` the recorder takes what arrived on each DDS
subscription (:class:`~softinduct_ros.nodes.polled_subscription.PolledSubscription`), with the
rmw receive time of each message as its log time (what ``ros2 bag record`` logs), instead of an
executor waking it per message: in its own process at 2,500 msg/s that is 0.10 core instead of
0.33 (docs/performance.md). With ``take_period_s = 0``, and in a composed process with in-process
delivery, a callback per message records it, with the system time when the callback runs as the
log time (``MessageInfo`` is not available there: rclpy 9.1's EventsExecutor raises SystemError
for a callback that takes it). Either way the log time is kept non-decreasing per topic.

Executor: in its own process the recorder spins under ``rclpy.experimental.EventsExecutor``:
with the default single-threaded executor it cost 0.61 core at 4,000 msg/s (callback per
message), under the events executor 0.19-0.23 core (docs/performance.md).

Concurrency: all callbacks (subscriptions, timers, services) run in one executor thread, so the
(not thread-safe) :class:`~softinduct_ros.bags.BagWriter` needs no lock. A disk or folder error stops writing (ERROR on ``/diagnostics`` and in the log) but
not the node; what was flushed stays recoverable with ``softinduct bag recover``.
"""

from __future__ import annotations

import enum
import importlib
import re
import time
from collections.abc import Iterable, Mapping, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.topic_endpoint_info import TopicEndpointInfo
from std_srvs.srv import Trigger

from softinduct_ros.bags.errors import BagConfigError, BagWriteError
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.polled_subscription import PolledSubscription
from softinduct_ros.nodes.runtime import main_for

__all__ = [
    "RecorderNode",
    "RecorderState",
    "TopicSelection",
    "default_bag_name",
    "main",
    "matched_qos",
    "message_class",
    "qos_from_yaml",
    "qos_to_yaml",
]

_NS_PER_S = 1_000_000_000

PARAMETERS = (
    ParameterSpec("topics", str, [], "topics to record (with regex empty and this empty: all)",
                  array=True, read_only=True),
    ParameterSpec("regex", str, "", "also record topics matching this Python regex", read_only=True),
    ParameterSpec("exclude_regex", str, "", "do not record topics matching this regex", read_only=True),
    ParameterSpec("output_dir", str, "bags", "folder that receives the bag folder", read_only=True),
    ParameterSpec("bag_name", str, "", "bag folder name (empty: rosbag2_YYYY_MM_DD-HH_MM_SS)",
                  read_only=True),
    ParameterSpec("max_bag_size_bytes", int, 0, "split at this file size (0: never, else >= 1024)",
                  unit="B", read_only=True, min_value=0, max_value=2**62),
    ParameterSpec("max_bag_duration_s", float, 0.0, "split at this file duration (0: never)",
                  unit="s", read_only=True, min_value=0.0, max_value=1e9),
    ParameterSpec("flush_interval_s", float, 1.0, "longest time data stays in memory (also a timer)",
                  unit="s", read_only=True, min_value=0.01, max_value=3600.0),
    ParameterSpec("compression", bool, True, "zstd-compress MCAP chunks", read_only=True),
    ParameterSpec("queue_depth", int, 10000, "subscription history depth (keep-last)",
                  read_only=True, min_value=1, max_value=100000),
    ParameterSpec("discovery_period_s", float, 0.5, "period of the new-topic discovery", unit="s",
                  read_only=True, min_value=0.05, max_value=60.0),
    ParameterSpec("diagnostics_period_s", float, 1.0, "period of /diagnostics reports", unit="s",
                  min_value=0.05, max_value=60.0),
    ParameterSpec("start_paused", bool, False, "start without writing until ~/resume",
                  read_only=True),
    ParameterSpec("take_period_s", float, 0.01, "read the DDS subscriptions this often, logging rmw "
                  "receive times (0: a callback per message, logging callback times)", unit="s",
                  read_only=True, min_value=0.0, max_value=1.0),
)


class RecorderState(enum.Enum):
    """What the recorder does with received messages."""

    RECORDING = "recording"
    PAUSED = "paused"
    FAILED = "failed"  # a write error stopped the bag; the node keeps running
    CLOSED = "closed"


class TopicSelection:
    """Which topic names to record: all, or a list and/or a regex; minus an exclude regex.

    Raises:
        ConfigurationError: a regex does not compile.
    """

    def __init__(self, topics: Sequence[str] = (), regex: str = "", exclude_regex: str = "") -> None:
        self.topics = frozenset(topics)
        self.regex = _compile(regex, "regex")
        self.exclude = _compile(exclude_regex, "exclude_regex")

    def __contains__(self, name: object) -> bool:
        if not isinstance(name, str) or (self.exclude and self.exclude.search(name)):
            return False
        if not self.topics and self.regex is None:
            return True
        return name in self.topics or bool(self.regex and self.regex.search(name))


def _compile(pattern: str, name: str) -> re.Pattern[str] | None:
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as err:
        raise ConfigurationError(f"{name} = {pattern!r} is not a valid regex ({err}); fix it") from err


def default_bag_name(now: datetime | None = None) -> str:
    """rosbag2's default bag folder name ``rosbag2_YYYY_MM_DD-HH_MM_SS`` (local time)."""
    return (now or datetime.now()).strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


def message_class(msgtype: str) -> type:
    """Import the rclpy message class of ``pkg/msg/Type`` (or ``pkg/Type``).

    Raises:
        ConfigurationError: the package or type is not installed.
    """
    parts = msgtype.split("/")
    package, name = parts[0], parts[-1]
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError) as err:
        raise ConfigurationError(
            f"message type {msgtype} is not installed (cannot import {package}.msg.{name}); "
            "install or build its interface package") from err


def _duration_dict(duration: Duration) -> dict[str, int]:
    sec, nsec = divmod(duration.nanoseconds, _NS_PER_S)
    return {"sec": int(sec), "nsec": int(nsec)}


def _qos_dict(qos: QoSProfile) -> dict[str, Any]:
    return {
        "history": qos.history.name.lower(),
        "depth": int(qos.depth),
        "reliability": qos.reliability.name.lower(),
        "durability": qos.durability.name.lower(),
        "deadline": _duration_dict(qos.deadline),
        "lifespan": _duration_dict(qos.lifespan),
        "liveliness": qos.liveliness.name.lower(),
        "liveliness_lease_duration": _duration_dict(qos.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(qos.avoid_ros_namespace_conventions),
    }


def qos_to_yaml(profiles: Iterable[QoSProfile]) -> str:
    """The rosbag2 ``offered_qos_profiles`` YAML list of ``profiles`` ('' for none)."""
    items = [_qos_dict(p) for p in profiles]
    return yaml.safe_dump(items, default_flow_style=None, sort_keys=False).strip() if items else ""


def _policy(enum_type: Any, text: Any, default: Any) -> Any:
    try:
        return enum_type[str(text).upper()]
    except KeyError:
        return default


def _duration(value: Any) -> Duration:
    if not isinstance(value, Mapping):
        return Duration()
    return Duration(nanoseconds=int(value.get("sec", 0)) * _NS_PER_S + int(value.get("nsec", 0)))


def _profile(item: Mapping[str, Any]) -> QoSProfile:
    return QoSProfile(
        history=_policy(HistoryPolicy, item.get("history"), HistoryPolicy.KEEP_LAST),
        depth=max(1, int(item.get("depth", 10) or 10)),
        reliability=_policy(ReliabilityPolicy, item.get("reliability"), ReliabilityPolicy.RELIABLE),
        durability=_policy(DurabilityPolicy, item.get("durability"), DurabilityPolicy.VOLATILE),
        deadline=_duration(item.get("deadline")),
        lifespan=_duration(item.get("lifespan")),
        liveliness=_policy(LivelinessPolicy, item.get("liveliness"), LivelinessPolicy.AUTOMATIC),
        liveliness_lease_duration=_duration(item.get("liveliness_lease_duration")),
    )


def qos_from_yaml(offered_qos_profiles: str) -> list[QoSProfile]:
    """Parse a rosbag2 ``offered_qos_profiles`` YAML list; unknown policies get ROS defaults."""
    loaded = yaml.safe_load(offered_qos_profiles) if offered_qos_profiles.strip() else []
    return [_profile(item) for item in loaded or [] if isinstance(item, Mapping)]


def matched_qos(offered: Sequence[QoSProfile], depth: int) -> QoSProfile:
    """The subscription QoS compatible with every offered profile (rosbag2's adaptation).

    Reliable only if all publishers are reliable, transient-local only if all are; keep-last
    ``depth``.
    """
    reliable = bool(offered) and all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class RecorderNode(SoftinductNode):
    """Records the selected topics into ``output_dir/bag_name`` (see the module docstring).

    Raises:
        ConfigurationError: bad regex, writer option, or an existing non-empty bag folder.
    """

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("recorder", PARAMETERS, **node_kwargs)
        p = self.params
        self.selection = TopicSelection(p["topics"], p["regex"], p["exclude_regex"])
        self.bag_dir = Path(p["output_dir"]) / (p["bag_name"] or default_bag_name())
        self.counts: dict[str, int] = {}
        self.dropped = 0
        self._recorded: dict[str, Any] = {}
        self._last_ns: dict[str, int] = {}
        self._skipped: set[str] = set()
        self._error = ""
        self.state = RecorderState.PAUSED if p["start_paused"] else RecorderState.RECORDING
        self.writer = self._open_writer()
        for name, handler in (("pause", self._on_pause), ("resume", self._on_resume),
                              ("split", self._on_split)):
            self.create_service(Trigger, f"~/{name}", handler)
        # a composed recorder with in-process delivery keeps callbacks: the bus hands it messages
        self._polled = p["take_period_s"] > 0.0 and getattr(self, "_local_bus", None) is None
        if self._polled:
            self.create_timer(p["take_period_s"], self._take)
        self.create_timer(p["flush_interval_s"], self._flush)
        self.create_timer(p["discovery_period_s"], self.discover)
        self.create_timer(p["diagnostics_period_s"], self._report)
        self.discover()

    # ------------------------------------------------------------------ writer
    def _open_writer(self) -> BagWriter | None:
        p = self.params
        try:
            writer = BagWriter(self.bag_dir, compression=p["compression"],
                               flush_interval_s=p["flush_interval_s"],
                               max_bag_size_bytes=p["max_bag_size_bytes"],
                               max_bag_duration_s=p["max_bag_duration_s"])
        except BagWriteError as err:
            self._fail(err)
            return None
        self.get_logger().info(f"recording into {self.bag_dir}")
        return writer

    def _fail(self, err: BagWriteError) -> None:
        """Stop writing after a disk/folder error; the node keeps running and reports ERROR."""
        self.state = RecorderState.FAILED
        self._error = str(err)
        self.get_logger().error(f"recording stopped: {err}")

    def _guarded(self, action: str, **options: bool) -> tuple[bool, str]:
        """Run ``writer.<action>(**options)`` unless failed; returns (success, message) for a service."""
        if self.writer is None or self.state in (RecorderState.FAILED, RecorderState.CLOSED):
            return False, f"not recording ({self.state.value}): {self._error}"
        try:
            result = getattr(self.writer, action)(**options)
        except BagWriteError as err:
            self._fail(err)
            return False, str(err)
        return True, str(result or action)

    def _flush(self) -> None:
        if self.state in (RecorderState.RECORDING, RecorderState.PAUSED):
            self._guarded("flush", wait=False)

    # ------------------------------------------------------------------ discovery
    def discover(self) -> None:
        """Subscribe to selected topics not yet recorded that now have publishers."""
        for name, types in self.get_topic_names_and_types():
            if name in self._recorded or name in self._skipped or name not in self.selection:
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if publishers:
                self._subscribe(name, types[0], publishers)

    def _subscribe(self, name: str, msgtype: str, publishers: list[TopicEndpointInfo]) -> None:
        offered = [info.qos_profile for info in publishers]
        try:
            msg_class = message_class(msgtype)
            if self.writer is not None and self.state is not RecorderState.FAILED:
                self.writer.add_topic(name, msgtype, qos_to_yaml(offered))
        except (ConfigurationError, BagConfigError) as err:
            self._skipped.add(name)
            self.get_logger().warning(f"not recording {name}: {err}")
            return
        except BagWriteError as err:
            self._fail(err)
        qos = matched_qos(offered, self.params["queue_depth"])
        if self._polled:
            self._recorded[name] = PolledSubscription(self, msg_class, name, qos)
        else:
            self._recorded[name] = self.create_subscription(
                msg_class, name, lambda data, topic=name: self._record(topic, data, time.time_ns()),
                qos, raw=True)
        self.counts.setdefault(name, 0)
        self.get_logger().info(f"recording {name} ({msgtype}, {qos.reliability.name.lower()}, "
                               f"{qos.durability.name.lower()})")

    # ------------------------------------------------------------------ messages
    def _take(self) -> None:
        """Record what arrived on the polled subscriptions since the last take."""
        limit = self.params["queue_depth"]
        for topic, subscription in self._recorded.items():
            for data, received_ns in subscription.take_all(limit):
                self._record(topic, data, received_ns or time.time_ns())

    def _record(self, topic: str, data: bytes, received_ns: int) -> None:
        if self.state is not RecorderState.RECORDING or self.writer is None:
            self.dropped += 1
            return
        log_time_ns = max(received_ns, self._last_ns.get(topic, 0))
        self._last_ns[topic] = log_time_ns
        try:
            self.writer.write(topic, data, log_time_ns)
        except BagWriteError as err:
            self._fail(err)
            return
        self.counts[topic] += 1

    # ------------------------------------------------------------------ services
    def _on_pause(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        return self._transition(RecorderState.RECORDING, RecorderState.PAUSED, response)

    def _on_resume(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        return self._transition(RecorderState.PAUSED, RecorderState.RECORDING, response)

    def _transition(self, source: RecorderState, target: RecorderState,
                    response: Trigger.Response) -> Trigger.Response:
        response.success = self.state in (source, target)
        if response.success:
            self.state = target
        response.message = f"state: {self.state.value}"
        self.get_logger().info(response.message)
        return response

    def _on_split(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self._guarded("split")
        return response

    # ------------------------------------------------------------------ diagnostics, close
    def bytes_written(self) -> int:
        """Bytes of the bag's storage files on disk."""
        files = self.writer.files if self.writer is not None else []
        return sum(path.stat().st_size for path in files if path.exists())

    def _report(self) -> None:
        level = {RecorderState.FAILED: Level.ERROR, RecorderState.PAUSED: Level.WARN}.get(
            self.state, Level.OK)
        message = self._error if self.state is RecorderState.FAILED else self.state.value
        values = {f"messages {topic}": count for topic, count in sorted(self.counts.items())}
        self.publish_diagnostics([self.status(
            "bag", level, message, state=self.state.value, path=self.bag_dir,
            bytes=self.bytes_written(), messages=sum(self.counts.values()), dropped=self.dropped,
            **values)])

    def close(self) -> None:
        """Record what is still waiting, finish the bag (index, summary, ``metadata.yaml``); after a
        write error only close."""
        if self._polled:
            self._take()
            for subscription in self._recorded.values():
                subscription.destroy()
            self._recorded.clear()
        if self.writer is not None and not self.writer.closed:
            try:
                self.writer.close()
            except BagWriteError as err:
                self._fail(err)
        if self.state is not RecorderState.FAILED:
            self.state = RecorderState.CLOSED
        self.get_logger().info(
            f"closed {self.bag_dir}: {sum(self.counts.values())} messages ({self.state.value})")


main = main_for(RecorderNode)

if __name__ == "__main__":
    main()
