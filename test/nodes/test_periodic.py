"""The periodic loop of the reader's and plant_sim's threads."""

from __future__ import annotations

import threading
import time

from softinduct_ros.nodes.periodic import run_periodically


def test_the_loop_runs_until_the_event_is_cleared() -> None:
    running, calls = threading.Event(), []
    running.set()

    def work() -> None:
        calls.append(time.monotonic())
        if len(calls) == 5:
            running.clear()

    run_periodically(0.001, running, work)
    assert len(calls) == 5


def test_a_stall_makes_up_at_most_one_period() -> None:
    running, calls = threading.Event(), []
    running.set()

    def work() -> None:
        calls.append(time.monotonic())
        if len(calls) == 1:
            time.sleep(0.2)  # 20 periods late
        if len(calls) == 4:
            running.clear()

    run_periodically(0.01, running, work)
    # After the stall the loop catches up one period (calls 2 and 3 at once), then keeps the period
    # again: call 4 waits about 10 ms, where a loop making up the whole backlog would fire 20 at once.
    assert calls[3] - calls[1] >= 0.005
