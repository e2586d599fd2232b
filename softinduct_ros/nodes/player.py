"""``player`` node: publish a bag's serialized messages with their original timing (``ros2 bag play``).

A dedicated thread walks the bag in log-time order and sleeps until each message is due
(``threading.Event.wait``, woken early by pause/resume/step/stop; no busy-spinning), then
publishes the CDR bytes as they are (``publisher.publish(bytes)``). Publishers use the QoS the
bag recorded as offered. The node's services and the optional ``/clock`` timer run in the
executor thread; they share only the :class:`PlaybackClock` and a few events with the player
thread. When the selection has been played (and ``loop`` is off) the node ends the process with
exit status 0; a bag found damaged during playback (a chunk failing its CRC or decompression)
ends it with one ``ERROR:`` line and exit status 1.
"""

from __future__ import annotations

import itertools
import sys
import threading
import time
from collections import deque
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from softinduct_ros.bags.reader import BagMessage, BagReader
from softinduct_ros.errors import ConfigurationError, SoftinductError
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.recorder import message_class, qos_from_yaml
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PlaybackClock", "PlayerNode", "main", "parse_remaps", "playback_qos"]

_NS_PER_S = 1_000_000_000
_LATENESS_WINDOW = 100_000  # messages kept for the lateness percentiles
_MIN_PLAYBACK_DEPTH = 100
_CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)

PARAMETERS = (
    ParameterSpec("bag", str, "", "bag folder or .mcap file to play", read_only=True),
    ParameterSpec("rate", float, 1.0, "playback speed factor", read_only=True,
                  min_value=0.001, max_value=1000.0),
    ParameterSpec("loop", bool, False, "start again at the end", read_only=True),
    ParameterSpec("start_offset_s", float, 0.0, "skip this much of the bag's start", unit="s",
                  read_only=True, min_value=0.0, max_value=1e9),
    ParameterSpec("duration_s", float, 0.0, "play only this much after the offset (0: to the end)",
                  unit="s", read_only=True, min_value=0.0, max_value=1e9),
    ParameterSpec("topics", str, [], "topics to play (empty: all)", array=True, read_only=True),
    ParameterSpec("remap", str, [], "topic remaps 'old:=new'", array=True, read_only=True),
    ParameterSpec("clock_rate_hz", float, 0.0, "publish /clock at this rate (0: no /clock)",
                  unit="Hz", read_only=True, min_value=0.0, max_value=10000.0),
    ParameterSpec("delay_s", float, 0.0, "wait before playing (lets subscribers discover us)",
                  unit="s", read_only=True, min_value=0.0, max_value=3600.0),
    ParameterSpec("start_paused", bool, False, "start paused (use ~/resume or ~/play_next)",
                  read_only=True),
    ParameterSpec("progress_period_s", float, 1.0, "period of progress reports", unit="s",
                  min_value=0.05, max_value=60.0),
)


def parse_remaps(remaps: Sequence[str]) -> dict[str, str]:
    """``['/old:=/new', ...]`` -> ``{'/old': '/new'}``.

    Raises:
        ConfigurationError: an entry is not ``old:=new`` with two fully qualified names.
    """
    result: dict[str, str] = {}
    for entry in remaps:
        old, sep, new = entry.partition(":=")
        if not sep or not old.startswith("/") or not new.startswith("/"):
            raise ConfigurationError(
                f"remap {entry!r} must be 'old:=new' with fully qualified topic names, "
                "e.g. '/inductance:=/replayed/inductance'")
        result[old] = new
    return result


def playback_qos(offered_qos_profiles: str) -> QoSProfile:
    """The publisher QoS for a recorded topic: reliable / transient-local only if all were.

    Discovery does not carry the history depth (recorded as 0), so the depth is at least
    ``_MIN_PLAYBACK_DEPTH``.
    """
    offered = qos_from_yaml(offered_qos_profiles)
    if not offered:
        return QoSProfile(depth=_MIN_PLAYBACK_DEPTH)
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        depth=max(_MIN_PLAYBACK_DEPTH, *(p.depth for p in offered)),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class _Anchor(NamedTuple):
    wall_s: float  # time.monotonic() at the anchor
    bag_ns: int  # bag log time at the anchor
    paused: bool


class PlaybackClock:
    """Maps bag time to wall time at ``rate``; pausing freezes bag time.

    The state is one immutable tuple replaced atomically, so other threads may read it.
    """

    def __init__(self, rate: float, bag_ns: int, paused: bool = False) -> None:
        self.rate = rate
        self._anchor = _Anchor(time.monotonic(), bag_ns, paused)

    @property
    def paused(self) -> bool:
        """True while bag time stands still."""
        return self._anchor.paused

    def bag_now_ns(self, wall_s: float | None = None) -> int:
        """Bag time in ns at ``wall_s`` (default now)."""
        anchor = self._anchor
        if anchor.paused:
            return anchor.bag_ns
        wall = time.monotonic() if wall_s is None else wall_s
        return anchor.bag_ns + round((wall - anchor.wall_s) * self.rate * _NS_PER_S)

    def due_s(self, bag_ns: int) -> float:
        """Monotonic wall time at which bag time ``bag_ns`` is reached (inf while paused)."""
        anchor = self._anchor
        if anchor.paused:
            return float("inf")
        return anchor.wall_s + (bag_ns - anchor.bag_ns) / (self.rate * _NS_PER_S)

    def set(self, bag_ns: int, paused: bool | None = None) -> None:
        """Re-anchor: bag time is ``bag_ns`` now."""
        keep = self._anchor.paused if paused is None else paused
        self._anchor = _Anchor(time.monotonic(), bag_ns, keep)

    def pause(self) -> None:
        """Freeze bag time."""
        self.set(self.bag_now_ns(), paused=True)

    def resume(self) -> None:
        """Let bag time run again from where it stopped."""
        self.set(self.bag_now_ns(), paused=False)


class PlayerNode(SoftinductNode):
    """Plays ``bag`` (see the module docstring).

    Raises:
        ConfigurationError: no bag given, bad remap, or a requested topic not in the bag.
        BagReadError: the bag cannot be read.
    """

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("player", PARAMETERS, **node_kwargs)
        p = self.params
        if not p["bag"]:
            raise ConfigurationError("parameter bag is empty; set it to a bag folder or .mcap file")
        self.remaps = parse_remaps(p["remap"])
        self.reader = BagReader(Path(p["bag"]))
        self.topics = list(p["topics"]) or sorted(self.reader.topics)
        self.reader.messages(self.topics)  # raises for a topic not in the bag
        self.start_ns = self.reader.start_ns + round(p["start_offset_s"] * _NS_PER_S)
        self.end_ns = (self.start_ns + round(p["duration_s"] * _NS_PER_S) if p["duration_s"]
                       else self.reader.end_ns + 1)
        self._topic_publishers = {name: self._publisher(name) for name in self.topics}
        self.clock = PlaybackClock(p["rate"], self.start_ns, paused=True)
        #: a ~/pause or ~/resume came before playback started: it wins over ``start_paused``
        self._controlled = False
        self._control_lock = threading.Lock()
        self.published = 0
        self.loops = 0
        self._lateness_s: deque[float] = deque(maxlen=_LATENESS_WINDOW)
        self._steps = threading.Semaphore(0)
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._finished = False
        for name, handler in (("pause", self._on_pause), ("resume", self._on_resume),
                              ("play_next", self._on_play_next)):
            self.create_service(Trigger, f"~/{name}", handler)
        if p["clock_rate_hz"] > 0.0:
            self._clock_pub = self.create_publisher(Clock, "/clock", _CLOCK_QOS)
            self.create_timer(1.0 / p["clock_rate_hz"], self._publish_clock)
        self.create_timer(p["progress_period_s"], self._report)
        self._thread = threading.Thread(target=self._run, name="player", daemon=True)
        self._thread.start()

    def _publisher(self, name: str) -> Any:
        topic = self.reader.topics[name]
        return self.create_publisher(message_class(topic.msgtype), self.remaps.get(name, name),
                                     playback_qos(topic.offered_qos_profiles))

    # ------------------------------------------------------------------ player thread
    def _run(self) -> None:
        try:
            self._play_all()
        except SoftinductError as err:  # BagReadError: damage found only when the chunk is read
            print(f"ERROR: {err}", file=sys.stderr, flush=True)
            self.request_stop(1)

    def _play_all(self) -> None:
        if self._stop.wait(self.params["delay_s"]):
            return
        first = True
        while not self._stop.is_set():
            messages = self._selection()
            with self._control_lock:  # a pause or resume answered while the first chunk was read stays
                start_paused = first and not self._controlled
                self.clock.set(self.start_ns, paused=self.params["start_paused"] if start_paused else None)
            first = False  # a new loop keeps the current pause state
            for message in messages:
                if not self._play(message):
                    return
            if not self.params["loop"]:
                break
            self.loops += 1
        self._finished = True
        self.get_logger().info(f"done: {self.published} messages published")
        self.request_stop(0)

    def _selection(self) -> Iterator[BagMessage]:
        """The selected messages with the first one already read, so the playback clock starts
        after the first chunk was decompressed (else the first messages come out in a burst)."""
        messages = self.reader.messages(self.topics, start_ns=self.start_ns, end_ns=self.end_ns)
        first = next(messages, None)
        return messages if first is None else itertools.chain([first], messages)

    def _play(self, message: BagMessage) -> bool:
        """Wait until ``message`` is due (or stepped), publish it; False when stopping."""
        while not self._stop.is_set():
            if self.clock.paused and self._steps.acquire(blocking=False):
                self.clock.set(message.log_time_ns)
                break
            delay_s = self.clock.due_s(message.log_time_ns) - time.monotonic()
            if delay_s <= 0.0:
                self._lateness_s.append(-delay_s)
                break
            self._wake.wait(min(delay_s, 1.0))
            self._wake.clear()
        else:
            return False
        self._topic_publishers[message.topic].publish(message.data)
        self.published += 1
        return True

    # ------------------------------------------------------------------ services, clock
    def _on_pause(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._control_lock:
            self._controlled = True
            self.clock.pause()
        return self._answer(response, True, "paused")

    def _on_resume(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._control_lock:
            self._controlled = True
            self.clock.resume()
        return self._answer(response, True, "playing")

    def _on_play_next(self, _request: Trigger.Request,
                      response: Trigger.Response) -> Trigger.Response:
        if not self.clock.paused:
            return self._answer(response, False, "play_next needs a paused player; call ~/pause")
        self._steps.release()
        return self._answer(response, True, "stepped")

    def _answer(self, response: Trigger.Response, success: bool, text: str) -> Trigger.Response:
        self._wake.set()
        response.success, response.message = success, text
        return response

    def _publish_clock(self) -> None:
        msg = Clock()
        sec, nanosec = divmod(self.clock.bag_now_ns(), _NS_PER_S)
        msg.clock.sec, msg.clock.nanosec = int(sec), int(nanosec)
        self._clock_pub.publish(msg)

    # ------------------------------------------------------------------ progress, close
    def lateness_s(self) -> tuple[float, float, float]:
        """Publish lateness behind schedule in s: (p50, p99, max) over the last messages."""
        if not self._lateness_s:
            return 0.0, 0.0, 0.0
        values = np.asarray(self._lateness_s)
        p50, p99 = np.percentile(values, [50.0, 99.0])
        return float(p50), float(p99), float(values.max())

    def _report(self) -> None:
        span_ns = max(1, self.end_ns - self.start_ns)
        done = min(1.0, max(0.0, (self.clock.bag_now_ns() - self.start_ns) / span_ns))
        p50, p99, worst = self.lateness_s()
        state = "done" if self._finished else "paused" if self.clock.paused else "playing"
        self.publish_diagnostics([self.status(
            "playback", Level.OK, state, progress=done, published=self.published, loops=self.loops,
            lateness_p50_s=p50, lateness_p99_s=p99, lateness_max_s=worst)])
        self.get_logger().info(
            f"{state} {100 * done:.0f} %: {self.published} messages, lateness p50 {1e3 * p50:.2f} "
            f"p99 {1e3 * p99:.2f} max {1e3 * worst:.2f} ms")

    def close(self) -> None:
        """Stop the player thread, report the final progress and close the bag."""
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=5.0)
        self._report()
        self.reader.close()


main = main_for(PlayerNode)

if __name__ == "__main__":
    main()
