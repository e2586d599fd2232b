"""Real-time scheduling of a node process: ``--realtime-priority N`` (Linux ``SCHED_FIFO``).

Every node executable (and the composed one) takes ``--realtime-priority N`` before
``--ros-args``: the process runs under the ``SCHED_FIFO`` policy at priority N (1-99), as
ros2_control's controller manager runs its loop at ``thread_priority`` 50. It is set before
rclpy starts, so every thread the process creates afterwards (DDS, executor, acquisition)
inherits it. A real-time process preempts every normally scheduled one at once: on a loaded
machine the sensing-to-valve chain no longer waits behind the plant simulator, tools or the
recorder (docs/performance.md measures it). Linux's real-time throttling
(``/proc/sys/kernel/sched_rt_runtime_us``, 95 % by default) keeps a runaway process from
freezing the machine.

Needs permission: root, ``CAP_SYS_NICE``, or an ``rtprio`` limit for the user (e.g.
``@realtime - rtprio 99`` in ``/etc/security/limits.conf`` and the user in group ``realtime``).
Without it the process warns once and runs with normal scheduling.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Sequence

from softinduct_ros.errors import ConfigurationError

__all__ = ["OPTION", "apply_realtime_priority", "realtime_priority"]

OPTION = "--realtime-priority"
_RANGE = (1, 99)


def realtime_priority(argv: Sequence[str]) -> int:
    """The ``--realtime-priority N`` (or ``=N``) given before ``--ros-args``; 0 when absent.

    Raises:
        ConfigurationError: N is not an integer in [1, 99] (0 also accepted: normal scheduling).
    """
    own = list(argv)
    if "--ros-args" in own:
        own = own[: own.index("--ros-args")]
    value: str | None = None
    for index, arg in enumerate(own):
        if arg == OPTION:
            value = own[index + 1] if index + 1 < len(own) else ""
        elif arg.startswith(OPTION + "="):
            value = arg.partition("=")[2]
    if value is None:
        return 0
    try:
        priority = int(value)
    except ValueError:
        priority = -1
    if priority != 0 and not _RANGE[0] <= priority <= _RANGE[1]:
        raise ConfigurationError(f"{OPTION} {value!r}: give an integer in [{_RANGE[0]}, {_RANGE[1]}] "
                                 "(SCHED_FIFO priority; 0: normal scheduling)")
    return priority


def apply_realtime_priority(priority: int) -> str:
    """Switch the process's threads (and those it creates later) to ``SCHED_FIFO`` at ``priority``.

    Returns:
        '' when done or when ``priority`` is 0; otherwise why it could not be done (the process
        keeps its normal scheduling).
    """
    if not priority:
        return ""
    if not hasattr(os, "sched_setscheduler"):
        return f"{OPTION} {priority}: this platform has no SCHED_FIFO; running with normal scheduling"
    try:
        for thread_id in _threads():
            os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return (f"{OPTION} {priority}: not permitted (needs root, CAP_SYS_NICE or an rtprio limit, e.g. "
                "'@realtime - rtprio 99' in /etc/security/limits.conf); running with normal scheduling")
    except OSError as err:
        return f"{OPTION} {priority}: {err}; running with normal scheduling"
    return ""


def _threads() -> list[int]:
    """The calling thread first (0), then the process's other threads (e.g. numpy's, made at import)."""
    try:
        others = [int(name) for name in os.listdir("/proc/self/task") if int(name) != threading.get_native_id()]
    except OSError:
        others = []
    return [0, *others]
