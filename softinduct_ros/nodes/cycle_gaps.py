"""How late a periodic cycle ran: the gaps between its calls (no rclpy; the pneumatics node reports them).

A cycle that should run every ``period_s`` can be held up by anything that stops its thread: a
long callback beside it, the host, or a publish blocked inside the middleware with the GIL held
(up to 1 s on a locked Fast DDS shared-memory port, docs/performance.md run Z). For the valve
cycle such a gap delays the valve commands and the watchdog's safe state by as much, so the node
says so, like ros2_control's controller manager reports an overrun.
"""

from __future__ import annotations

import math

__all__ = ["CycleGaps"]


class CycleGaps:
    """Gaps between successive calls of :meth:`tick`; a gap above ``late_after_s`` is a late cycle.

    Args:
        late_after_s: The longest gap that still counts as on time, s (> 0).
    """

    def __init__(self, late_after_s: float) -> None:
        if not late_after_s > 0.0:
            raise ValueError(f"late_after_s must be > 0, got {late_after_s!r}")
        self.late_after_s = late_after_s
        self.late_cycles = 0  #: late cycles since the start
        self._last_s = math.nan
        self._longest_s = 0.0  # since the last report

    def tick(self, now_s: float) -> float | None:
        """Record a call at ``now_s`` (monotonic s); return its gap if the cycle was late, else None."""
        gap_s, self._last_s = now_s - self._last_s, now_s
        if math.isnan(gap_s):
            return None
        self._longest_s = max(self._longest_s, gap_s)
        if gap_s <= self.late_after_s:
            return None
        self.late_cycles += 1
        return gap_s

    def take_longest(self) -> float:
        """The longest gap since the previous call of this method (0 before two ticks), then start over."""
        longest_s, self._longest_s = self._longest_s, 0.0
        return longest_s
