"""The machine a benchmark ran on, and CPU time of processes and of the whole machine (/proc).

Pure (no rclpy): versions are read from the installed distributions' metadata.
"""

from __future__ import annotations

import importlib.metadata
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

__all__ = ["cpu_seconds", "describe_machine", "host_speed", "load_average", "machine_busy_seconds"]

_DISTRIBUTIONS = ("ros-rclpy", "ros-rmw", "ros-rmw-fastrtps-cpp", "rosbags", "mcap", "numpy")
_CLOCK_TICKS_PER_S = os.sysconf("SC_CLK_TCK")


def _version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def load_average() -> tuple[float, float, float]:
    """The 1, 5 and 15 minute load averages (runnable processes)."""
    return os.getloadavg()


def describe_machine() -> dict[str, Any]:
    """CPU count, platform, Python and middleware versions, current load average."""
    return {
        "cpu_count": os.cpu_count(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "python": sys.version.split()[0],
        "rmw_implementation": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp (default)"),
        "versions": {name: _version(name) for name in _DISTRIBUTIONS},
        "load_average": list(load_average()),
    }


def _python_workload(iterations: int) -> float:
    """Dict lookups, float arithmetic and a call per iteration: the kind of work a node's callback does."""
    values, total = {"gain": 1.5, "offset": 2.0}, 0.0
    for i in range(iterations):
        total += math.sqrt(values["gain"] * i + values["offset"])
    return total


def host_speed(repeats: int = 20, iterations: int = 10_000, wakeups: int = 100) -> dict[str, float]:
    """How fast this host runs our kind of work right now (about 0.15 s): the same figures move 2-3x
    within an hour on the benchmark VM (docs/performance.md), so each graph run records them.

    ``python_us_per_1000``: a fixed pure-Python workload, best of ``repeats`` (us per 1000
    iterations); ``wakeup_cpu_us``: the process CPU time one 1 ms sleep and wake-up costs, median
    of ``wakeups`` (what a node pays per message it waits for). Larger is slower for both."""
    best_s = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        _python_workload(iterations)
        best_s = min(best_s, time.perf_counter() - start)
    costs = []
    for _ in range(wakeups):
        start = time.process_time()
        time.sleep(0.001)
        costs.append(time.process_time() - start)
    costs.sort()
    return {"python_us_per_1000": 1e9 * best_s / iterations, "wakeup_cpu_us": 1e6 * costs[len(costs) // 2]}


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` (all its threads), s; NaN once it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return float("nan")
    # Fields after "(comm)": state is index 0, utime index 11, stime index 12 (proc(5) 14, 15).
    return (int(fields[11]) + int(fields[12])) / _CLOCK_TICKS_PER_S


def machine_busy_seconds() -> tuple[float, float]:
    """``(busy_s, total_s)`` summed over all CPUs since boot, from /proc/stat."""
    values = [int(v) for v in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    idle = values[3] + values[4]  # idle + iowait
    total = sum(values[:8])
    return (total - idle) / _CLOCK_TICKS_PER_S, total / _CLOCK_TICKS_PER_S
