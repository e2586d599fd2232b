"""Helpers for tests that run real ROS 2 processes over DDS.

Every test gets its own random ``ROS_DOMAIN_ID`` and loopback-only discovery, every wait is
bounded, and every child process is stopped (SIGINT, then SIGKILL of its whole process group)
when the test ends, pass or fail.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

__all__ = ["PYTHON", "REPO", "UDP_LOOPBACK_PROFILE", "ProcessGroup", "ros_environment", "udp_loopback_environment",
           "wait_for"]

REPO = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
UDP_LOOPBACK_PROFILE = REPO / "config" / "fastdds_udp_loopback.xml"


def ros_environment(domain_id: int | None = None) -> dict[str, str]:
    """The environment for a child ROS process isolated in its own DDS domain on loopback."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id if domain_id is not None else random.SystemRandom().randint(1, 101))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env["RCUTILS_LOGGING_BUFFERED_STREAM"] = "0"
    return env


def udp_loopback_environment(domain_id: int | None = None) -> dict[str, str]:
    """:func:`ros_environment` with Fast DDS on UDP over loopback only (config/fastdds_udp_loopback.xml),
    no shared memory: for tests that SIGKILL nodes (docs/performance.md, run Z: a process killed while it
    writes into a shared-memory port can stall other processes' writes into it for 1 s each)."""
    env = ros_environment(domain_id)
    del env["ROS_AUTOMATIC_DISCOVERY_RANGE"]  # LOCALHOST makes rmw_fastrtps add shared memory back
    env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(UDP_LOOPBACK_PROFILE)
    return env


class ProcessGroup:
    """Starts child processes with output to files, and stops all of them on :meth:`close`."""

    def __init__(self, log_dir: Path, env: dict[str, str]) -> None:
        self.log_dir = log_dir
        self.env = env
        self._procs: list[tuple[subprocess.Popen[bytes], Path]] = []

    def start(self, args: Sequence[str], name: str, env: dict[str, str] | None = None) -> subprocess.Popen[bytes]:
        """Start ``args``; stdout+stderr go to ``<log_dir>/<name>.log``."""
        log = self.log_dir / f"{name}.log"
        handle = log.open("wb")
        proc = subprocess.Popen(list(args), stdout=handle, stderr=subprocess.STDOUT, env=env or self.env,
                                cwd=REPO, start_new_session=True)
        handle.close()
        self._procs.append((proc, log))
        return proc

    def log(self, proc: subprocess.Popen[bytes]) -> str:
        """Everything ``proc`` printed so far."""
        for candidate, path in self._procs:
            if candidate is proc:
                return path.read_text(errors="replace")
        raise KeyError(proc)

    def stop(self, proc: subprocess.Popen[bytes], sig: int = signal.SIGINT, timeout_s: float = 10.0) -> int:
        """Send ``sig``, wait up to ``timeout_s``, then SIGKILL the group; return the exit code."""
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
            try:
                proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        return proc.returncode

    def close(self) -> None:
        """Stop every process still running."""
        for proc, _ in self._procs:
            self.stop(proc, timeout_s=5.0)


def wait_for(condition: Callable[[], bool], timeout_s: float, interval_s: float = 0.05) -> bool:
    """Poll ``condition`` until it is true or ``timeout_s`` passed; return its last value."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(interval_s)
    return condition()


def probe_messages(group: ProcessGroup, duration_s: float, *topics: str, timeout_s: float = 60.0) -> list[dict]:
    """Run ``test/ros_scripts/topic_probe.py`` for ``duration_s`` and return its messages.

    ``topics`` are ``/topic:pkg/msg/Type[:sensor|:reliable|:latched]`` specs.
    """
    import json

    probe = group.start([PYTHON, str(REPO / "test" / "ros_scripts" / "topic_probe.py"), str(duration_s), *topics],
                        f"probe-{time.monotonic_ns()}")
    if not wait_for(lambda: probe.poll() is not None, timeout_s=timeout_s):
        group.stop(probe)
        raise AssertionError(f"topic probe did not finish within {timeout_s} s")
    return [json.loads(line) for line in group.log(probe).splitlines() if line.startswith("{")]


def executable(name: str) -> str:
    """Path of an installed console script of the venv running the tests."""
    return str(Path(sys.executable).parent / name)


def console_scripts() -> set[str]:
    """Console scripts of the installed softinduct_ros (the venv's record, not a stale egg-info in the tree)."""
    import importlib.metadata
    import sysconfig

    site = [sysconfig.get_paths()["purelib"]]
    dists = [d for d in importlib.metadata.distributions(path=site) if d.metadata["Name"] == "softinduct_ros"]
    return {ep.name for dist in dists for ep in dist.entry_points if ep.group == "console_scripts"}
