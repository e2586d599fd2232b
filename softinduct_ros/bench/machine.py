"""The machine a benchmark ran on, and CPU time of processes and of the whole machine (/proc).

Pure (no rclpy): versions are read from the installed distributions' metadata.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
import sys
from pathlib import Path
from typing import Any

__all__ = ["cpu_seconds", "describe_machine", "load_average", "machine_busy_seconds"]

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
