"""The loop of a node's own real-time thread (acquisition in ``ldc1614_reader``, integration in ``plant_sim``).

A dedicated thread with a monotonic-clock loop costs less than an executor timer at 1 kHz (in
``plant_sim`` the timer was about a third of the node's CPU) and does not wait behind the
executor's other callbacks.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

__all__ = ["run_periodically"]


def run_periodically(period_s: float, running: threading.Event, work: Callable[[], None]) -> None:
    """Call ``work`` every ``period_s`` (s, monotonic clock) while ``running`` is set.

    The loop of an acquisition or integration thread: it sleeps until each deadline; a call that
    comes late runs at once, but at most one period of backlog is made up (no bursts after a stall).
    """
    deadline = time.monotonic()
    while running.is_set():
        deadline = max(deadline + period_s, time.monotonic() - period_s)
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        work()
