"""Header-stamp freshness: is a message's ``header.stamp`` too old, or from the future?

Derived messages keep the acquisition stamp of the scan they come from (DESIGN.md §2), so the
age of a stamp (receiver clock minus stamp) is the sensing-to-here latency. A consumer rejects a
message whose stamp is older than ``max_age_s`` (stale data, a stuck upstream node, a bag replayed
without ``/clock``) or more than ``max_future_s`` ahead of its clock (a skewed clock, a bad
publisher). A zero stamp (never set) and a receiver clock that has not started (ROS time 0 under
``use_sim_time`` before the first ``/clock``) cannot be judged and are rejected too, each with its
own reason. Either limit at 0 disables its check; both at 0 accept every stamp.

Pure: integer nanoseconds in, a :class:`StampVerdict` out; :class:`StampGate` adds the counts
that nodes report on ``/diagnostics``.
"""

from __future__ import annotations

import enum
import math
from collections import Counter
from dataclasses import dataclass

from softinduct_ros.control.checks import require_non_negative

__all__ = ["FreshnessConfig", "StampGate", "StampVerdict", "judge_stamp", "stamp_age_s"]

_NS_PER_S = 1_000_000_000


class StampVerdict(enum.Enum):
    """The judgement of one header stamp."""

    FRESH = "fresh"
    STALE = "stale"  #: older than max_age_s
    FUTURE = "future"  #: more than max_future_s ahead of the receiver clock
    UNSTAMPED = "unstamped"  #: stamp 0: the publisher never set it
    NO_CLOCK = "no_clock"  #: receiver clock at 0 (use_sim_time without /clock yet)


@dataclass(frozen=True)
class FreshnessConfig:
    """Limits of the stamp check.

    Attributes:
        max_age_s: oldest accepted stamp, s behind the receiver clock (0: no age check).
        max_future_s: most a stamp may be ahead of the receiver clock, s (0: no future check).
    """

    max_age_s: float = 0.5
    max_future_s: float = 0.05

    def __post_init__(self) -> None:
        require_non_negative("FreshnessConfig", "max_age_s", self.max_age_s)
        require_non_negative("FreshnessConfig", "max_future_s", self.max_future_s)

    @property
    def enabled(self) -> bool:
        """True when at least one check is on."""
        return self.max_age_s > 0.0 or self.max_future_s > 0.0


def stamp_age_s(stamp_ns: int, now_ns: int) -> float:
    """Age of a stamp, s (negative: from the future)."""
    return (now_ns - stamp_ns) / _NS_PER_S


def judge_stamp(stamp_ns: int, now_ns: int, config: FreshnessConfig) -> StampVerdict:
    """Judge ``stamp_ns`` against the receiver clock ``now_ns`` (both ns since the clock's epoch).

    Args:
        stamp_ns: the message's ``header.stamp`` in ns.
        now_ns: the receiver's clock (ROS time: ``/clock`` under ``use_sim_time``) in ns.
        config: the limits.

    Returns:
        FRESH when accepted; otherwise the reason for the rejection.
    """
    if not config.enabled:
        return StampVerdict.FRESH
    if now_ns <= 0:
        return StampVerdict.NO_CLOCK
    if stamp_ns <= 0 and config.max_age_s > 0.0:
        return StampVerdict.UNSTAMPED
    age_s = stamp_age_s(stamp_ns, now_ns)
    if config.max_age_s > 0.0 and age_s > config.max_age_s:
        return StampVerdict.STALE
    if config.max_future_s > 0.0 and -age_s > config.max_future_s:
        return StampVerdict.FUTURE
    return StampVerdict.FRESH


class StampGate:
    """A :func:`judge_stamp` with per-reason counts of the rejections since the last report.

    Args:
        config: the limits (replace with :meth:`configure`).
    """

    def __init__(self, config: FreshnessConfig) -> None:
        self.config = config
        self._rejected: Counter[StampVerdict] = Counter()
        self._worst_age_s = 0.0

    def configure(self, config: FreshnessConfig) -> None:
        """Use new limits from the next message on (counts are kept)."""
        self.config = config

    def admit(self, stamp_ns: int, now_ns: int) -> StampVerdict:
        """Judge one stamp and count it when rejected; returns the verdict."""
        verdict = judge_stamp(stamp_ns, now_ns, self.config)
        if verdict is not StampVerdict.FRESH:
            self._rejected[verdict] += 1
            age_s = stamp_age_s(stamp_ns, now_ns)
            if math.isfinite(age_s) and abs(age_s) > abs(self._worst_age_s):
                self._worst_age_s = age_s
        return verdict

    def take_counts(self) -> tuple[dict[str, int], float]:
        """Rejections per reason since the last call (every reason, 0 when none) and the
        rejected stamp age farthest from 0 (s, negative: future); both restart."""
        counts = {v.value: self._rejected[v] for v in StampVerdict if v is not StampVerdict.FRESH}
        worst, self._worst_age_s = self._worst_age_s, 0.0
        self._rejected.clear()
        return counts, worst
