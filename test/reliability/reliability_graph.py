"""The revolute simulation graph as real processes, plus a monitor whose log the tests read."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path

from ros_testing import PYTHON, REPO, ProcessGroup, executable, wait_for

__all__ = ["CHAIN", "FITTED_CALIBRATION", "GRAPH", "OVERRIDES", "Graph", "Monitor", "now_s", "safe_after",
           "start_node"]

CONFIG = REPO / "config"
MONITOR = str(Path(__file__).with_name("reliability_monitor.py"))
#: Nodes of the closed loop, started in this order (plant first: the reader is fed by it).
GRAPH = ("plant_sim", "ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics",
         "reference")
#: The sensing-to-valve chain that the composed deployment runs in one process (as
#: launch/revolute_sim_composed.launch.yaml does); its process is called ``sensing_control``.
CHAIN = ("ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics")
COMPOSED = "sensing_control"
#: The calibration `softinduct experiment revolute` fitted on a simulated sweep (lengths, Eq 5.5
#: polynomials, compliance), for graphs that should track the simulated joint, not the seed's.
FITTED_CALIBRATION = CONFIG / "experiments" / "revolute.yaml"
#: Per-node overrides of the fault tests: a stale estimate silences the controller (so the
#: pneumatics watchdog is what acts), venting takes one cycle, diagnostics come often.
OVERRIDES: dict[str, tuple[str, ...]] = {
    "controller": ("on_stale:=silence", "diagnostics_period_s:=0.2"),
    # The seed-default calibration does not match the simulated braids: the two muscles'
    # angles disagree, which the redundancy check flags; the safety chain is what is tested here.
    "joint_estimator": ("fault_detection:=false",),
    "pneumatics": ("slew_rate_pa_per_s:=1.0e9", "diagnostics_period_s:=0.1"),
    "reference": ("start_delay_s:=0.0", "wait_for_subscribers:=0", "step_duration_s:=2.0", "repeat:=100"),
}


def _params_files(names: Sequence[str], extra: Sequence[Path]) -> list[str]:
    """``--params-file`` arguments: config/<name>.yaml per node, config/revolute_sim.yaml, ``extra``."""
    files = [*(CONFIG / f"{name}.yaml" for name in names), CONFIG / "revolute_sim.yaml", *extra]
    return [arg for path in files for arg in ("--params-file", str(path))]


def start_node(processes: ProcessGroup, name: str, *params: str, log_name: str = "",
               overrides: Mapping[str, tuple[str, ...]] = OVERRIDES,
               params_files: Sequence[Path] = ()) -> subprocess.Popen[bytes]:
    """Start ``name`` with config/<name>.yaml, config/revolute_sim.yaml, ``params_files`` and ``-p`` overrides."""
    args = [executable(name), "--ros-args", *_params_files([name], params_files)]
    for param in (*overrides.get(name, ()), *params):
        args += ["-p", param]
    return processes.start(args, log_name or name)


def start_composed(processes: ProcessGroup, log_name: str, params_files: Sequence[Path] = (),
                   nodes: Sequence[str] = CHAIN,
                   overrides: Mapping[str, tuple[str, ...]] | None = None) -> subprocess.Popen[bytes]:
    """Start ``nodes`` (default the :data:`CHAIN`) in one ``composed`` process under the events executor.

    ``overrides`` of those nodes reach each one through ``--param NODE:NAME:=VALUE`` (a ``-p``
    would apply to every node of the process); none by default: the chain runs on its files.
    """
    params = [arg for node in nodes for rule in (overrides or {}).get(node, ()) for arg in ("--param", f"{node}:{rule}")]
    args = [executable("composed"), "--nodes", ",".join(nodes), "--executor", "events", *params, "--ros-args",
            *_params_files(nodes, params_files)]
    return processes.start(args, log_name)


class Monitor:
    """The monitor process and its parsed JSON lines (re-read on each access)."""

    def __init__(self, processes: ProcessGroup, *options: str) -> None:
        self._processes = processes
        self.proc = processes.start([PYTHON, MONITOR, *options], "monitor")

    def _all_records(self) -> Iterator[dict]:
        for line in self._processes.log(self.proc).splitlines():
            if line.startswith("{"):
                try:
                    yield json.loads(line)
                except json.JSONDecodeError:  # a line still being written
                    continue

    def records(self, topic: str, since_s: float = 0.0) -> list[dict]:
        """Records of ``topic`` received at or after monotonic time ``since_s``."""
        return [r for r in self._all_records() if r["topic"] == topic and r["t"] >= since_s]

    def diagnostics(self, name: str, since_s: float = 0.0) -> list[dict]:
        """``/diagnostics`` statuses called ``name`` since ``since_s``."""
        return [r for r in self.records("/diagnostics", since_s) if r["name"] == name]

    def wait(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        return wait_for(condition, timeout_s, interval_s=0.1)

    def last_seen(self) -> str:
        """Per topic (and per status on /diagnostics): how long ago the monitor last received it."""
        now = now_s()
        last = {r["topic"] + (f" {r['name']!r}" if "name" in r else ""): r for r in self._all_records()}
        return "\n".join(f"{key}: {now - r['t']:.2f} s ago" + (f", {r['message']!r}, values {r['values']}"
                                                           if key.endswith("safety'") else "")
                         for key, r in sorted(last.items()))


class Graph:
    """The closed-loop graph: one process per node (or the chain composed), restartable by name.

    With ``composed`` the ``composed_nodes`` (default the :data:`CHAIN`) run as one process called
    ``sensing_control``; ``overrides`` apply only to the nodes outside it unless ``all_in_one``
    (every node of ``nodes`` composed, overrides passed with ``--param``).
    """

    def __init__(self, processes: ProcessGroup, nodes: Sequence[str] = GRAPH,
                 overrides: Mapping[str, tuple[str, ...]] = OVERRIDES, *, composed: bool = False,
                 params_files: Sequence[Path] = (), all_in_one: bool = False) -> None:
        self.processes = processes
        self.overrides = overrides
        self.params_files = tuple(params_files)
        self.composed_nodes = tuple(nodes) if all_in_one else CHAIN
        self._composed_overrides = overrides if all_in_one else None
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.starts = 0
        chain_started = False
        for name in nodes:
            if (composed or all_in_one) and name in self.composed_nodes:
                if not chain_started:
                    self.start(COMPOSED)
                chain_started = True
            else:
                self.start(name)

    def start(self, name: str) -> subprocess.Popen[bytes]:
        self.starts += 1
        log_name = f"{name}-{self.starts}"
        if name == COMPOSED:
            self.procs[name] = start_composed(self.processes, log_name, self.params_files, self.composed_nodes,
                                              self._composed_overrides)
        else:
            self.procs[name] = start_node(self.processes, name, log_name=log_name, overrides=self.overrides,
                                          params_files=self.params_files)
        return self.procs[name]

    def running(self) -> list[str]:
        return sorted(name for name, proc in self.procs.items() if proc.poll() is None)

    def logs(self, tail_chars: int = 2000) -> str:
        return "\n".join(f"--- {n}\n{self.processes.log(p)[-tail_chars:]}" for n, p in self.procs.items())

    def stall_report(self, monitor: Monitor) -> str:
        """For a wait that timed out: what the monitor last received, and the Python stacks of
        every running process (``SIGUSR1``: the runtime's faulthandler dump) in the logs."""
        for proc in (*self.procs.values(), monitor.proc):
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGUSR1)
        time.sleep(1.0)  # the dumps reach the log files
        own_lines = [line for line in self.processes.log(monitor.proc).splitlines() if not line.startswith("{")]
        stacks = "--- monitor (its lines other than records)\n" + "\n".join(own_lines[-80:])
        return f"running: {self.running()}\nmonitor last received:\n{monitor.last_seen()}\n{self.logs(5000)}\n{stacks}"


def safe_after(monitor: Monitor, since_s: float, safe_pa: float = 0.0) -> float | None:
    """Monotonic time of the first all-``safe_pa`` /valve_command after ``since_s`` (None: none)."""
    for record in monitor.records("/valve_command", since_s):
        if all(p == safe_pa for p in record["p"]):
            return float(record["t"])
    return None


def now_s() -> float:
    return time.monotonic()
