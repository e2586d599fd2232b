"""Periodic work of a node: the reader's acquisition (``ldc1614_reader``), the integration (``plant_sim``).

:func:`start_periodic` runs the work in one of two ways:

- **its own thread** (a node alone in its process): a monotonic-clock loop costs less than an
  executor timer at 1 kHz (in ``plant_sim`` the timer was about a third of the node's CPU) and
  does not wait behind the executor's other callbacks;
- **on the thread that spins the executor**, when the process asked for it
  (:func:`run_periodic_on_executor`; the composed executable's ``--periodic executor``, its
  default): :func:`~softinduct_ros.nodes.runtime.run_nodes` runs every due work between two
  executor events and waits for events only until the next deadline. With in-process delivery
  (:mod:`softinduct_ros.nodes.intra_process`) a publish from the work then reaches the other
  nodes at once: the whole chain from the scan to the valve command runs in one call, without a
  queue, a task or a thread wake-up per message. On this 2-core VM each wake-up of a sleeping
  thread costs ~40 us of CPU and slows the code after it about 2x, which is what this saves
  (every node in one process at 1 kHz: docs/performance.md, run M). The cost: a long callback
  of another node (a recorder flushing to disk) delays the work, as it delays any callback.

Both keep the same schedule (:func:`next_deadline`): a call that comes late runs at once, but at
most one period of backlog is made up (no bursts after a stall). Both fail the same way: work
that raises is never called again and its ``on_failure`` gets the exception (on the thread that
ran it); the nodes pass one that logs it and ends the process after every node's ``close()``
(:meth:`~softinduct_ros.nodes.base.SoftinductNode.start_periodic_work`), so that a reader or a
plant that stopped never leaves the rest of the graph running as if it were alive.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from rclpy.context import Context

from softinduct_ros.nodes.per_context import PerContext

__all__ = ["ExecutorLoops", "FailureHandler", "PeriodicTask", "executor_loops", "next_deadline", "run_periodic_on_executor",
           "run_periodically", "start_periodic"]


def next_deadline(due_s: float, period_s: float, now_s: float) -> float:
    """The deadline after a call due at ``due_s`` made at ``now_s``: one period on from the due time,
    which counts as no more than one period in the past."""
    return max(due_s, now_s - period_s) + period_s


def run_periodically(period_s: float, running: threading.Event, work: Callable[[], None]) -> None:
    """Call ``work`` every ``period_s`` (s, monotonic clock) while ``running`` is set (a thread's loop)."""
    deadline = time.monotonic() + period_s
    while running.is_set():
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)
            if not running.is_set():  # stopped while asleep: no call after stop()
                return
        deadline = next_deadline(deadline, period_s, time.monotonic())
        work()


FailureHandler = Callable[[Exception], None]


class PeriodicTask:
    """``work`` every ``period_s`` until :meth:`stop` or until it raises, on its own thread or on
    the executor's (see the module). A raising ``work`` stops the task; ``on_failure`` gets the
    exception (without one it propagates: to ``threading.excepthook``, or out of :meth:`ExecutorLoops.run_due`)."""

    def __init__(self, name: str, period_s: float, work: Callable[[], None], loops: ExecutorLoops | None,
                 on_failure: FailureHandler | None = None) -> None:
        if not period_s > 0.0:
            raise ValueError(f"periodic work {name!r}: period {period_s!r} s must be > 0")
        self.name, self.period_s, self.work, self.on_failure = name, period_s, work, on_failure
        #: next call, monotonic s (executor loops only)
        self.deadline_s = time.monotonic() + period_s
        self._running = threading.Event()
        self._running.set()
        self._thread: threading.Thread | None = None
        if loops is None:
            self._thread = threading.Thread(target=run_periodically, args=(period_s, self._running, self.call),
                                            name=name, daemon=True)
            self._thread.start()
        else:
            loops.add(self)

    def call(self) -> None:
        """Run the work once; if it raises, stop and hand the exception to ``on_failure``."""
        try:
            self.work()
        except Exception as err:
            self._running.clear()
            if self.on_failure is None:
                raise
            self.on_failure(err)

    @property
    def running(self) -> bool:
        """False once stopped."""
        return self._running.is_set()

    @property
    def on_executor(self) -> bool:
        """The work runs on the thread that spins the executor."""
        return self._thread is None

    def stop(self, timeout_s: float = 2.0) -> None:
        """No call starts after this returns (its own thread: waits up to ``timeout_s`` for the current one)."""
        self._running.clear()
        if self._thread is not None and self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=timeout_s)


class ExecutorLoops:
    """The periodic tasks that the spinning thread of one context runs between executor events."""

    def __init__(self) -> None:
        self._tasks: tuple[PeriodicTask, ...] = ()

    def add(self, task: PeriodicTask) -> None:
        """Run ``task`` from the next :meth:`run_due` on."""
        self._tasks = (*self._tasks, task)

    def run_due(self) -> float:
        """Call every task whose deadline has come (each at most once) and return the seconds until
        the next deadline (``inf`` without tasks); stopped tasks are dropped."""
        now = time.monotonic()
        nearest = float("inf")
        stopped = False
        for task in self._tasks:
            if not task.running:
                stopped = True
                continue
            if now >= task.deadline_s:
                task.deadline_s = next_deadline(task.deadline_s, task.period_s, now)
                task.call()
                now = time.monotonic()
            nearest = min(nearest, task.deadline_s)
        if stopped:
            self._tasks = tuple(task for task in self._tasks if task.running)
        return nearest - now


def run_periodic_on_executor(context: Context) -> ExecutorLoops:
    """Make the periodic work of nodes created afterwards on ``context`` run on its spinning thread."""
    return _LOOPS.enable(context)


def executor_loops(context: Context) -> ExecutorLoops | None:
    """The loops of ``context`` (see :func:`run_periodic_on_executor`), or None: each work has its own thread."""
    return _LOOPS.get(context)


def start_periodic(context: Context, name: str, period_s: float, work: Callable[[], None],
                   on_failure: FailureHandler | None = None) -> PeriodicTask:
    """Start ``work`` every ``period_s`` for a node on ``context``: on the executor's thread if the
    process asked for it, else on a new daemon thread called ``name`` (see :class:`PeriodicTask`)."""
    return PeriodicTask(name, period_s, work, executor_loops(context), on_failure)


_LOOPS: PerContext[ExecutorLoops] = PerContext(ExecutorLoops)
