"""The periodic work of the reader and plant_sim: on threads of their own or on the spinning thread."""

from __future__ import annotations

import threading
import time

import pytest

from softinduct_ros.nodes.periodic import ExecutorLoops, PeriodicTask, run_periodically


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


def _loops_with(period_s: float, work) -> tuple[ExecutorLoops, PeriodicTask]:
    loops = ExecutorLoops()
    return loops, PeriodicTask("test", period_s, work, loops)


def test_on_the_executor_a_task_runs_when_due_and_the_loop_says_when_the_next_is() -> None:
    calls = []
    loops, task = _loops_with(0.2, lambda: calls.append(threading.get_ident()))
    assert task.on_executor
    first_wait = loops.run_due()
    assert calls == [] and 0.0 < first_wait <= 0.2  # the first call comes one period after the start
    time.sleep(first_wait + 0.001)
    wait = loops.run_due()
    assert calls == [threading.get_ident()]  # on the calling (spinning) thread
    assert 0.0 < wait <= 0.2


def test_on_the_executor_a_stall_makes_up_at_most_one_period() -> None:
    calls = []
    loops, _task = _loops_with(0.05, lambda: calls.append(time.monotonic()))
    time.sleep(1.0)  # 20 periods late
    for _ in range(3):
        loops.run_due()
    # late: one call, then one catch-up call at once, then the period again (a third call now
    # would mean the backlog is being made up)
    assert len(calls) == 2
    assert 0.025 <= loops.run_due() <= 0.05


def test_a_stopped_task_is_not_called_again_and_leaves_the_loop() -> None:
    calls = []
    loops, task = _loops_with(0.001, lambda: calls.append(1))
    task.stop()
    time.sleep(0.005)
    assert loops.run_due() == float("inf") and calls == []


def test_a_task_of_its_own_runs_on_a_thread_until_stopped() -> None:
    threads = []
    task = PeriodicTask("own-thread", 0.001, lambda: threads.append(threading.get_ident()), None)
    deadline = time.monotonic() + 5.0
    while len(threads) < 3 and time.monotonic() < deadline:
        time.sleep(0.005)
    task.stop()
    count = len(threads)
    time.sleep(0.01)
    assert not task.on_executor and count >= 3 and len(threads) == count
    assert threading.get_ident() not in threads


def test_a_non_positive_period_is_refused() -> None:
    with pytest.raises(ValueError, match="must be > 0"):
        PeriodicTask("bad", 0.0, lambda: None, None)


def test_a_thread_stopped_while_it_sleeps_makes_no_further_call() -> None:
    calls = []
    task = PeriodicTask("sleeper", 0.3, lambda: calls.append(1), None)
    time.sleep(0.05)  # the thread sleeps toward its first deadline
    task.stop()
    assert calls == []


def _failing_on_call(n: int, calls: list[int]):
    def work() -> None:
        calls.append(len(calls) + 1)
        if len(calls) == n:
            raise RuntimeError(f"fault on call {n}")
    return work


def test_on_the_executor_raising_work_stops_reports_once_and_the_other_tasks_go_on() -> None:
    calls, others, failures = [], [], []
    loops = ExecutorLoops()
    failing = PeriodicTask("failing", 0.001, _failing_on_call(2, calls), loops, failures.append)
    PeriodicTask("other", 0.001, lambda: others.append(1), loops)
    deadline = time.monotonic() + 5.0
    while len(others) < 10 and time.monotonic() < deadline:
        time.sleep(max(0.0, loops.run_due()))
    assert calls == [1, 2] and not failing.running
    assert [str(err) for err in failures] == ["fault on call 2"]
    assert len(others) >= 10


def test_on_its_own_thread_raising_work_stops_the_thread_and_reports_once() -> None:
    calls, failures = [], []
    task = PeriodicTask("failing", 0.001, _failing_on_call(3, calls), None, failures.append)
    deadline = time.monotonic() + 5.0
    while task.running and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.02)
    assert calls == [1, 2, 3] and not task.running
    assert [str(err) for err in failures] == ["fault on call 3"]


def test_without_a_failure_handler_the_exception_propagates_from_the_loop() -> None:
    loops = ExecutorLoops()
    task = PeriodicTask("failing", 0.001, _failing_on_call(1, []), loops)
    time.sleep(0.002)
    with pytest.raises(RuntimeError, match="fault on call 1"):
        loops.run_due()
    assert not task.running
