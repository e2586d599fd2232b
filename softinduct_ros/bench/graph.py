"""Benchmark: the revolute-joint graph's end-to-end latency, loss, jitter and CPU, per deployment.

One run starts the simulated revolute graph of ``launch/revolute_sim.launch.yaml`` (plant_sim,
ldc1614_reader, calibration, joint_estimator, controller, pneumatics, reference, recorder) as
real processes in their own DDS domain. An observer gives the arrival time and header stamp of
every message on the chain's topics (:class:`Observer`): the graph's own recorder (its log time
is the rmw receive time in its own process, since run T; before, the time its callback ran; the
default, since a recording graph has it anyway) or, in
addition, :mod:`softinduct_ros.nodes.timing_probe`. An extra subscriber in another process is
not free: every DDS write to another process costs the publisher 50-100 us of wall time on this
machine with the GIL held (docs/performance.md), so the probe adds that per chain topic.
Derived messages keep the scan's stamp, so:

- end-to-end latency = arrival of ``/valve_command`` at the observer - its stamp (scan
  acquisition): 5 middleware hops (reader -> calibration -> joint_estimator -> controller ->
  pneumatics -> observer); the ``/inductance`` arrival - stamp in the same run is the one-hop
  floor (in-process delivery skips the hops between the composed nodes);
- loss per one-to-one hop = stamps of the upstream topic never seen downstream (the controller
  at a fixed rate samples the estimates: that hop is not one-to-one and is not counted), plus
  gaps in ``/inductance.sequence``;
- jitter = p99 of |inter-arrival - nominal period|;
- CPU = process CPU time / wall time over the measurement window (/proc), per process.

Pure: this module starts processes and analyses ``.npz`` files; it never imports rclpy.
"""

from __future__ import annotations

import enum
import itertools
import math
import os
import random
import signal
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from softinduct_ros.bench.machine import cpu_seconds, load_average, machine_busy_seconds

__all__ = [
    "CHAIN",
    "CHAIN_NODES",
    "PLANT_TOPIC",
    "Deployment",
    "GraphConfig",
    "Observer",
    "bag_records",
    "bag_stamps",
    "chain_figures",
    "hop_loss",
    "jitter_p99_ms",
    "latency_ms",
    "observer_priority",
    "plant_real_time_fraction",
    "playback_error_ms",
    "reader_parameters",
    "relay_chain_topics",
    "run_graph",
    "run_player",
    "run_reader",
    "run_relay_chain",
]

REPO = Path(__file__).resolve().parents[2]
CONFIG_DIR = REPO / "config"
#: The nodes from scan to valve command.
CHAIN_NODES = ("ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics")
GRAPH_NODES = ("plant_sim", *CHAIN_NODES, "reference", "recorder")
#: The measured chain, scan to valve command: (topic, type, best effort).
CHAIN: tuple[tuple[str, str, bool], ...] = (
    ("/inductance", "softinduct_msgs/msg/InductanceArray", True),
    ("/actuator_lengths", "softinduct_msgs/msg/ActuatorLengthArray", True),
    ("/joint_estimate", "softinduct_msgs/msg/JointEstimate", False),
    ("/pressure_setpoint", "softinduct_msgs/msg/PressureArray", False),
    ("/valve_command", "softinduct_msgs/msg/PressureArray", False),
)
_E2E_HOPS = len(CHAIN)
#: Every data topic of the graph (the chain's, the plant's, the reference's, the estimator's
#: joint states): the window opens only once the recorder has subscribed to all of them. Seen
#: before: the plant, at normal priority beside a SCHED_FIFO chain, was discovered 2 s late,
#: inside the window, and just before the recorder logged its new subscriptions every topic (the
#: first hop too) reached it 0.33 s late while the reader's sequence had no gap.
#: the plant's topic that tells whether it kept real time (:func:`plant_real_time_fraction`)
PLANT_TOPIC = "/sim/ground_truth"
GRAPH_TOPICS = (*(name for name, _, _ in CHAIN), "/joint_states", "/joint_reference", "/pressures",
                "/sim/coil_inductance", "/sim/ground_truth", "/sim/actuator_lengths")
_CDR_STAMP = struct.Struct("<iI")  # header.stamp after the 4-byte CDR encapsulation header  # reader -> ... -> pneumatics -> probe


class Observer(enum.Enum):
    """Who records the arrival of the chain's messages."""

    RECORDER = "recorder"  #: the graph's recorder (log time and header stamp from its bag)
    PROBE = "probe"  #: an extra timing_probe process subscribed to every chain topic


class Deployment(enum.Enum):
    """How the graph's nodes are grouped into processes."""

    PER_PROCESS = "per_process"  #: every node its own process (its console script: EventsExecutor)
    #: every node alone in the composed executable under ``executor`` (``single``: the baseline)
    PER_PROCESS_COMPOSED = "per_process_composed"
    #: the sensing-to-valve chain in one process; plant_sim, reference, recorder apart
    #: (launch/revolute_sim_composed.launch.yaml)
    COMPOSED = "composed"
    #: every node of the graph (plant_sim, reference and recorder too) in one composed process
    #: (launch/revolute_sim_all_in_one.launch.yaml)
    ALL_IN_ONE = "all_in_one"


def observer_priority(chain_priority: int) -> int:
    """The observer's (recorder's, probe's) SCHED_FIFO priority: 10 below the chain's, so that it
    never delays it (0: normal scheduling)."""
    return max(1, chain_priority - 10) if chain_priority else 0


@dataclass(frozen=True)
class GraphConfig:
    """One measured configuration.

    Attributes:
        deployment: process grouping.
        executor: ``events`` / ``single`` / ``multi`` for composed groups.
        sense_rate_hz: reader scan rate (plant publish rate too), Hz.
        control_rate_hz: controller rate, Hz; 0 = one cycle per estimate.
        valve_rate_hz: pneumatics fixed command rate, Hz.
        publish_on_setpoint: pneumatics also publishes at once on each set-point.
        duration_s: measurement window, s.
        warmup_s: time after the first valve command before the window opens, s.
        recorder: include the recorder node.
        intra_process: composed groups deliver between their nodes in-process (``--intra-process
            auto``; off: through DDS, the baseline).
        observer: who records the chain's arrivals (the recorder needs ``recorder``).
        switch_interval_s: the composed processes' GIL switch interval (``--switch-interval-s``;
            None: the executable's default).
        realtime_priority: SCHED_FIFO priority of the processes of the sensing-to-valve chain
            (``--realtime-priority``), the recorder 10 below, the plant and reference normal; 0: off.
        periodic: where the composed processes run the reader's polls and the plant's ticks
            (``--periodic``): ``executor`` (the spinning thread, the default) or ``thread``.
    """

    deployment: Deployment = Deployment.COMPOSED
    executor: str = "events"
    sense_rate_hz: float = 1000.0
    control_rate_hz: float = 0.0
    valve_rate_hz: float = 250.0
    publish_on_setpoint: bool = True
    duration_s: float = 60.0
    warmup_s: float = 2.0
    recorder: bool = True
    intra_process: bool = True
    observer: Observer = Observer.RECORDER
    switch_interval_s: float | None = None
    realtime_priority: int = 0
    periodic: str = "executor"
    label: str = field(default="", compare=False)

    @property
    def name(self) -> str:
        """A short description used in tables."""
        if self.label:
            return self.label
        control = "per estimate" if self.control_rate_hz == 0 else f"{self.control_rate_hz:g} Hz"
        valve = f"{self.valve_rate_hz:g} Hz" + (" + on set-point" if self.publish_on_setpoint else "")
        executor = "" if self.deployment is Deployment.PER_PROCESS else f"/{self.executor}"
        if self.deployment in (Deployment.COMPOSED, Deployment.ALL_IN_ONE) and not self.intra_process:
            executor += " via DDS"
        if self.observer is Observer.PROBE:
            executor += ", probe on every chain topic"
        if self.switch_interval_s is not None:
            executor += f", GIL switch {self.switch_interval_s * 1e3:g} ms"
        if self.periodic != "executor":
            executor += f", periodic work on its own {self.periodic}"
        if self.realtime_priority:
            executor += f", chain SCHED_FIFO {self.realtime_priority} (recorder {self.recorder_priority})"
        return (f"{self.deployment.value}{executor}, sense {self.sense_rate_hz:g} Hz, control {control}, "
                f"valves {valve}")

    @property
    def recorder_priority(self) -> int:
        """The recorder's SCHED_FIFO priority (:func:`observer_priority` of the chain's)."""
        return observer_priority(self.realtime_priority)

    def priority_of(self, group: Sequence[str]) -> int:
        """The ``--realtime-priority`` of the process running ``group`` (0: normal scheduling)."""
        if set(group) & set(CHAIN_NODES):
            return self.realtime_priority
        return self.recorder_priority if "recorder" in group else 0

    def process_groups(self) -> list[list[str]]:
        """Node names per process."""
        nodes = [n for n in GRAPH_NODES if self.recorder or n != "recorder"]
        if self.deployment in (Deployment.PER_PROCESS, Deployment.PER_PROCESS_COMPOSED):
            return [[n] for n in nodes]
        if self.deployment is Deployment.ALL_IN_ONE:
            return [nodes]
        return [[n for n in nodes if n in CHAIN_NODES]] + [[n] for n in nodes if n not in CHAIN_NODES]


def bench_parameters(config: GraphConfig, bag_dir: Path) -> dict[str, Any]:
    """The per-node parameter overrides of this configuration (on top of config/revolute_sim.yaml)."""
    rate = config.sense_rate_hz
    sections: dict[str, dict[str, Any]] = {
        "plant_sim": {"publish_rate_hz": rate},
        "ldc1614_reader": {"sample_rate_hz": rate},
        "joint_estimator": {"sample_rate_hz": rate},
        "controller": {"rate_hz": config.control_rate_hz},
        "pneumatics": {"rate_hz": config.valve_rate_hz, "publish_on_setpoint": config.publish_on_setpoint},
        "reference": {"start_delay_s": 0.0},
        "recorder": {"output_dir": str(bag_dir), "bag_name": "graph"},
    }
    return {node: {"ros__parameters": values} for node, values in sections.items()}


def _command(group: Sequence[str], config: GraphConfig, params_file: Path) -> list[str]:
    files = [CONFIG_DIR / f"{node}.yaml" for node in group] + [CONFIG_DIR / "revolute_sim.yaml", params_file]
    ros_args = [*_priority_args(config.priority_of(group)), "--ros-args",
                *[arg for path in files for arg in ("--params-file", str(path))]]
    # The recorder always runs its own console script (EventsExecutor since it takes no MessageInfo);
    # composed, the nodes left apart run their console scripts as in the composed launch file.
    alone = config.deployment is Deployment.COMPOSED and len(group) == 1
    if config.deployment is Deployment.PER_PROCESS or alone or list(group) == ["recorder"]:
        return [sys.executable, "-m", f"softinduct_ros.nodes.{group[0]}", *ros_args]
    switch = [] if config.switch_interval_s is None else ["--switch-interval-s", str(config.switch_interval_s)]
    return [sys.executable, "-m", "softinduct_ros.nodes.composed", "--nodes", ",".join(group),
            "--executor", config.executor, "--intra-process", "auto" if config.intra_process else "off", *switch,
            "--periodic", config.periodic, *ros_args]


def ros_environment() -> dict[str, str]:
    """A child environment in its own random DDS domain, discovery on loopback only."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


class _Processes:
    """Child processes with logs; stopped with SIGINT, then SIGKILL after a timeout."""

    def __init__(self, workdir: Path, env: Mapping[str, str]) -> None:
        self.workdir, self.env = workdir, dict(env)
        self.procs: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, label: str, command: Sequence[str]) -> None:
        with (self.workdir / f"{label}.log").open("wb") as log:
            self.procs[label] = subprocess.Popen(list(command), stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                                 cwd=REPO, start_new_session=True)

    def log(self, label: str) -> str:
        return (self.workdir / f"{label}.log").read_text(errors="replace")

    def stop(self, labels: Sequence[str], timeout_s: float = 10.0) -> dict[str, int]:
        """SIGINT ``labels`` together, wait, SIGKILL stragglers; returns their exit codes."""
        for label in labels:
            if self.procs[label].poll() is None:
                os.killpg(self.procs[label].pid, signal.SIGINT)
        deadline = time.monotonic() + timeout_s
        codes = {}
        for label in labels:
            try:
                codes[label] = self.procs[label].wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(self.procs[label].pid, signal.SIGKILL)
                codes[label] = self.procs[label].wait(timeout=5.0)
        return codes


def _wait_for_text(procs: _Processes, label: str, texts: Sequence[str], timeout_s: float) -> bool:
    """Wait until the log of ``label`` holds every one of ``texts`` (False: timeout or a process ended)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        log = procs.log(label)
        if all(text in log for text in texts):
            return True
        if any(p.poll() is not None for p in procs.procs.values()):
            return False
        time.sleep(0.1)
    return False


def _cpu_snapshot(procs: _Processes) -> dict[str, float]:
    return {label: cpu_seconds(proc.pid) for label, proc in procs.procs.items()}


def _probe_command(output: Path, topics: Sequence[tuple[str, str, bool]], priority: int = 0) -> list[str]:
    spec = ",".join(f"{name}={kind}" + (":sensor" if best_effort else "") for name, kind, best_effort in topics)
    return [sys.executable, "-m", "softinduct_ros.nodes.timing_probe", *_priority_args(priority),
            "--output", str(output), "--topics", spec]


def _priority_args(priority: int) -> list[str]:
    return ["--realtime-priority", str(priority)] if priority else []


def measure_processes(procs: _Processes, duration_s: float) -> dict[str, Any]:
    """Sleep through the window; CPU of each process and of the machine, and the stamp window."""
    cpu0, busy0, wall0, t0_ns = _cpu_snapshot(procs), machine_busy_seconds(), time.monotonic(), time.time_ns()
    time.sleep(duration_s)
    cpu1, busy1, wall1, t1_ns = _cpu_snapshot(procs), machine_busy_seconds(), time.monotonic(), time.time_ns()
    wall = wall1 - wall0
    return {"window_ns": (t0_ns, t1_ns), "wall_s": wall,
            "cpu_cores": {label: (cpu1[label] - cpu0[label]) / wall for label in cpu0},
            "machine_busy_cores": (busy1[0] - busy0[0]) / wall, "load_average": list(load_average())}


def run_graph(config: GraphConfig, workdir: Path | None = None, startup_timeout_s: float = 60.0) -> dict[str, Any]:
    """Run ``config`` and return its figures (see :func:`chain_figures`) plus CPU and exit codes.

    Raises:
        RuntimeError: within ``startup_timeout_s`` the graph produced no ``/valve_command`` or the
            recorder did not subscribe to every one of :data:`GRAPH_TOPICS` (the message names the
            log folder).
    """
    if config.observer is Observer.RECORDER and not config.recorder:
        raise ValueError(f"graph {config.name}: the recorder observes the chain; run it (recorder=True) or use the probe")
    workdir = Path(tempfile.mkdtemp(prefix="softinduct-bench-")) if workdir is None else workdir
    workdir.mkdir(parents=True, exist_ok=True)
    params = workdir / "bench_params.yaml"
    bag = workdir / "bags" / "graph"
    params.write_text(yaml.safe_dump(bench_parameters(config, bag.parent)))
    procs = _Processes(workdir, ros_environment())
    probe = config.observer is Observer.PROBE
    if probe:
        procs.start("probe", _probe_command(workdir / "probe.npz", CHAIN))
    groups = config.process_groups()
    labels = ["+".join(group) for group in groups]
    for label, group in zip(labels, groups, strict=True):
        procs.start(label, _command(group, config, params))
    recorder_label = next((label for label, group in zip(labels, groups, strict=True) if "recorder" in group), "")
    watched, ready = (("probe", ["first /valve_command"]) if probe
                      else (recorder_label, [f"recording {topic} (" for topic in GRAPH_TOPICS]))
    try:
        if not _wait_for_text(procs, watched, ready, startup_timeout_s):
            raise RuntimeError(f"graph {config.name}: no /valve_command or not every topic recorded within "
                               f"{startup_timeout_s} s (logs in {workdir})")
        time.sleep(config.warmup_s)
        measured = measure_processes(procs, config.duration_s)
        time.sleep(0.3)  # let the window's last messages arrive
    finally:
        probe_code = procs.stop(["probe"]) if probe else {}
        codes = procs.stop(labels)
    # one pass over the bag: the chain's records (unless the probe observed it) and the plant's topic
    bag_topics = [*([] if probe else [name for name, _, _ in CHAIN]), *([PLANT_TOPIC] if config.recorder else [])]
    from_bag = bag_records(bag, bag_topics) if bag_topics else {}
    records = np.load(workdir / "probe.npz") if probe else from_bag
    figures = chain_figures(records, measured["window_ns"], config)
    plant = math.nan if not config.recorder else plant_real_time_fraction(
        from_bag[f"{PLANT_TOPIC}/recv_ns"], measured["window_ns"], config.sense_rate_hz)
    graph_cpu = sum(measured["cpu_cores"][label] for label in labels)
    return {"config": config.name, **figures, "graph_cpu_cores": graph_cpu,
            "process_cpu_cores": {label: measured["cpu_cores"][label] for label in labels},
            "probe_cpu_cores": measured["cpu_cores"].get("probe", 0.0),
            "plant_real_time_fraction": plant,
            "machine_busy_cores": measured["machine_busy_cores"], "observer": config.observer.value,
            "load_average": measured["load_average"], "exit_codes": {**codes, **probe_code},
            "bag": str(bag) if config.recorder else None, "logs": str(workdir)}


# --- analysis (pure numpy) -------------------------------------------------------------------------


def plant_real_time_fraction(recv_ns: np.ndarray, window_ns: tuple[int, int], publish_rate_hz: float) -> float:
    """How much of the window the simulated plant kept real time: its ``/sim/ground_truth``
    messages in the window over ``publish_rate_hz`` x the window (it publishes once per period of
    simulated time and drops the simulated time it cannot catch up, so a starved plant publishes
    fewer). Below 1 the closed loop ran against a plant slower than the wall clock."""
    start_ns, end_ns = window_ns
    inside = int(np.count_nonzero((recv_ns >= start_ns) & (recv_ns < end_ns)))
    return inside / (publish_rate_hz * (end_ns - start_ns) * 1e-9)


def _first_arrivals(recv_ns: np.ndarray, stamp_ns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep the first arrival of each stamp (the pneumatics repeat a command at their fixed rate)."""
    stamps, index = np.unique(stamp_ns, return_index=True)
    return recv_ns[index], stamps


def latency_ms(recv_ns: np.ndarray, stamp_ns: np.ndarray) -> dict[str, float]:
    """p50, p99, p99.9 and max of ``recv - stamp`` over first arrivals, ms (NaN when empty)."""
    recv, stamps = _first_arrivals(recv_ns, stamp_ns)
    if recv.size == 0:
        return dict.fromkeys(("p50", "p99", "p99_9", "max"), float("nan"))
    delay = (recv - stamps) * 1e-6
    p50, p99, p999 = np.percentile(delay, [50.0, 99.0, 99.9])
    return {"p50": float(p50), "p99": float(p99), "p99_9": float(p999), "max": float(delay.max())}


def jitter_p99_ms(recv_ns: np.ndarray, nominal_hz: float) -> float:
    """p99 of |inter-arrival time - 1/nominal_hz|, ms (NaN with fewer than 2 messages)."""
    if recv_ns.size < 2:
        return float("nan")
    deviation = np.abs(np.diff(np.sort(recv_ns)) * 1e-9 - 1.0 / nominal_hz) * 1e3
    return float(np.percentile(deviation, 99.0))


def hop_loss(upstream_stamps: np.ndarray, downstream_stamps: np.ndarray) -> int:
    """Upstream stamps that never appear downstream."""
    return int(np.setdiff1d(upstream_stamps, downstream_stamps).size)


def _sequence_gaps(tail: np.ndarray) -> int:
    """Missing ``/inductance`` sequence numbers between the first and last received."""
    seq = np.unique(tail)
    return int(seq[-1] - seq[0] + 1 - seq.size) if seq.size else 0


def _nominal_rates(config: GraphConfig) -> dict[str, float]:
    control = config.control_rate_hz or config.sense_rate_hz
    valves = control if config.publish_on_setpoint else config.valve_rate_hz
    rate = config.sense_rate_hz
    return {"/inductance": rate, "/actuator_lengths": rate, "/joint_estimate": rate,
            "/pressure_setpoint": control, "/valve_command": valves}


def _in_window(data: Mapping[str, np.ndarray], topic: str, window_ns: tuple[int, int]) -> tuple[np.ndarray, ...]:
    recv, stamp, tail = data[f"{topic}/recv_ns"], data[f"{topic}/stamp_ns"], data[f"{topic}/tail"]
    keep = (stamp >= window_ns[0]) & (stamp < window_ns[1])
    return recv[keep], stamp[keep], tail[keep]


def _topic_figures(data: Mapping[str, np.ndarray], window_ns: tuple[int, int], config: GraphConfig,
                   ) -> dict[str, dict[str, Any]]:
    duration_s = (window_ns[1] - window_ns[0]) * 1e-9
    topics: dict[str, dict[str, Any]] = {}
    for topic, nominal_hz in _nominal_rates(config).items():
        recv, stamp, _ = _in_window(data, topic, window_ns)
        first_recv, _ = _first_arrivals(recv, stamp)
        topics[topic] = {"messages": int(first_recv.size), "rate_hz": first_recv.size / duration_s,
                         "nominal_rate_hz": nominal_hz, "latency_ms": latency_ms(recv, stamp),
                         "jitter_p99_ms": jitter_p99_ms(first_recv, nominal_hz)}
    return topics


def _losses(data: Mapping[str, np.ndarray], window_ns: tuple[int, int], config: GraphConfig) -> dict[str, int]:
    """Loss per one-to-one hop; the downstream window is wider so in-flight messages count as arrived."""
    wide = (window_ns[0], window_ns[1] + 200_000_000)
    names = [topic for topic, _, _ in CHAIN]
    losses = {"/inductance sequence gaps": _sequence_gaps(_in_window(data, names[0], window_ns)[2])}
    for upstream, downstream in itertools.pairwise(names):
        if upstream == "/joint_estimate" and config.control_rate_hz > 0:
            continue  # a fixed-rate controller samples the estimates
        up = np.unique(_in_window(data, upstream, window_ns)[1])
        down = np.unique(_in_window(data, downstream, wide)[1])
        losses[f"{upstream} -> {downstream}"] = hop_loss(up, down)
    return losses


def chain_figures(data: Mapping[str, np.ndarray], window_ns: tuple[int, int], config: GraphConfig,
                  ) -> dict[str, Any]:
    """Latency, floor, loss and jitter figures of one run from the probe's records."""
    topics = _topic_figures(data, window_ns, config)
    losses = _losses(data, window_ns, config)
    floor = topics["/inductance"]["latency_ms"]
    e2e = topics["/valve_command"]["latency_ms"]
    return {"e2e_latency_ms": e2e, "hops": _E2E_HOPS, "one_hop_latency_ms": floor,
            "middleware_limit_ms": {"p50": _E2E_HOPS * floor["p50"], "p99": _E2E_HOPS * floor["p99"]},
            "lost_messages": losses, "e2e_lost_messages": int(sum(losses.values())),
            "scan_rate_hz": topics["/inductance"]["rate_hz"], "topics": topics}


# --- the reader alone: one hop and the scan rate through the node ---------------------------------


def reader_parameters(n_channels: int, rate_hz: float) -> dict[str, Any]:
    """An emulated-chip reader with ``n_channels`` seed braids (390 pF, 2-8 uH) and no plant."""
    return {"ldc1614_reader": {"ros__parameters": {
        "channel_names": [f"coil_{i}" for i in range(n_channels)], "tank_capacitance_f": [390e-12] * n_channels,
        "inductance_min_h": [2e-6] * n_channels, "inductance_max_h": [8e-6] * n_channels,
        "sim_inductance_h": [4.5e-6] * n_channels, "sample_rate_hz": rate_hz}}}


def run_reader(n_channels: int, rate_hz: float, duration_s: float, workdir: Path,
               startup_timeout_s: float = 60.0) -> dict[str, Any]:
    """The reader node alone (own process, default executor) and the probe: rate, one-hop latency, CPU."""
    workdir.mkdir(parents=True, exist_ok=True)
    params = workdir / "reader_params.yaml"
    params.write_text(yaml.safe_dump(reader_parameters(n_channels, rate_hz)))
    procs = _Processes(workdir, ros_environment())
    topic = CHAIN[0]
    procs.start("probe", _probe_command(workdir / "probe.npz", [topic]))
    procs.start("reader", [sys.executable, "-m", "softinduct_ros.nodes.ldc1614_reader", "--ros-args",
                           "--params-file", str(CONFIG_DIR / "ldc1614_reader.yaml"), "--params-file", str(params)])
    try:
        if not _wait_for_text(procs, "probe", [f"first {topic[0]}"], startup_timeout_s):
            raise RuntimeError(f"reader with {n_channels} channel(s): no scan within {startup_timeout_s} s "
                               f"(logs in {workdir})")
        time.sleep(1.0)
        measured = measure_processes(procs, duration_s)
        time.sleep(0.2)
    finally:
        codes = {**procs.stop(["probe"]), **procs.stop(["reader"])}
    recv, stamp, tail = _in_window(np.load(workdir / "probe.npz"), topic[0], measured["window_ns"])
    window_s = (measured["window_ns"][1] - measured["window_ns"][0]) * 1e-9
    return {"channels": n_channels, "requested_rate_hz": rate_hz, "scan_rate_hz": recv.size / window_s,
            "one_hop_latency_ms": latency_ms(recv, stamp), "jitter_p99_ms": jitter_p99_ms(recv, rate_hz),
            "sequence_gaps": _sequence_gaps(tail), "reader_cpu_cores": measured["cpu_cores"]["reader"],
            "machine_busy_cores": measured["machine_busy_cores"], "load_average": measured["load_average"],
            "exit_codes": codes}


# --- the floor of a per-process chain: minimal relays ----------------------------------------------


def relay_chain_topics() -> list[tuple[str, str, bool]]:
    """``/relay_0`` .. one topic per hop of :data:`CHAIN`, with its reliability (all InductanceArray)."""
    return [(f"/relay_{i}", CHAIN[0][1], best_effort) for i, (_, _, best_effort) in enumerate(CHAIN)]


def run_relay_chain(rate_hz: float, duration_s: float, workdir: Path, realtime_priority: int = 0,
                    startup_timeout_s: float = 60.0) -> dict[str, Any]:
    """The graph chain's floor: a source and minimal relays (:mod:`softinduct_ros.nodes.bench_relay`),
    one process each under the node processes' executor, as many hops as :data:`CHAIN` to the
    probe, which subscribes to every topic as the recorder does in the graph. With
    ``realtime_priority`` the relays run under SCHED_FIFO at it and the probe 10 below, as the
    graph's chain and recorder (:func:`observer_priority`)."""
    workdir.mkdir(parents=True, exist_ok=True)
    topics = relay_chain_topics()
    specs = [name + (":sensor" if best_effort else "") for name, _, best_effort in topics]
    procs = _Processes(workdir, ros_environment())
    probe_priority = observer_priority(realtime_priority)
    procs.start("probe", _probe_command(workdir / "probe.npz", topics, probe_priority))
    relay = [sys.executable, "-m", "softinduct_ros.nodes.bench_relay", *_priority_args(realtime_priority)]
    labels = [f"relay_{i}" for i in range(1, len(topics))]
    for label, (upstream, downstream) in zip(labels, itertools.pairwise(specs), strict=True):
        procs.start(label, [*relay, "--input", upstream, "--output", downstream])
    procs.start("source", [*relay, "--output", specs[0], "--rate-hz", str(rate_hz)])
    last = topics[-1][0]
    try:
        if not _wait_for_text(procs, "probe", [f"first {last}"], startup_timeout_s):
            raise RuntimeError(f"relay chain: nothing reached {last} within {startup_timeout_s} s (logs in {workdir})")
        time.sleep(1.0)
        measured = measure_processes(procs, duration_s)
        time.sleep(0.3)
    finally:
        codes = {**procs.stop(["probe"]), **procs.stop(["source", *labels])}
    data, window = np.load(workdir / "probe.npz"), measured["window_ns"]
    wide = (window[0], window[1] + 200_000_000)
    names = [name for name, _, _ in topics]
    losses = {f"{up} -> {down}": hop_loss(np.unique(_in_window(data, up, window)[1]),
                                          np.unique(_in_window(data, down, wide)[1]))
              for up, down in itertools.pairwise(names)}
    first_recv, first_stamp, _ = _in_window(data, names[0], window)
    last_recv, last_stamp, _ = _in_window(data, last, window)
    scheduling = f", SCHED_FIFO {realtime_priority} (probe {probe_priority})" if realtime_priority else ""
    return {"config": f"source + {len(labels)} relays, own processes (EventsExecutor), {rate_hz:g} Hz{scheduling}",
            "hops": len(topics), "e2e_latency_ms": latency_ms(last_recv, last_stamp),
            "one_hop_latency_ms": latency_ms(first_recv, first_stamp), "lost_messages": losses,
            "e2e_lost_messages": int(sum(losses.values())),
            "rate_hz": first_recv.size / ((window[1] - window[0]) * 1e-9),
            "process_cpu_cores": measured["cpu_cores"], "machine_busy_cores": measured["machine_busy_cores"],
            "load_average": measured["load_average"], "exit_codes": codes}


# --- the player: timing accuracy of a replay ------------------------------------------------------


def playback_error_ms(recv_ns: np.ndarray, log_ns: np.ndarray) -> dict[str, float]:
    """|arrival offset - recorded log-time offset| from the first message: p50, p99, max, ms.

    ``log_ns`` are the bag's log times (when the recorder received each message), which is
    what the player reproduces.
    """
    if recv_ns.size < 2:
        return dict.fromkeys(("p50", "p99", "max"), float("nan"))
    order = np.argsort(log_ns)
    recv, logged = recv_ns[order], log_ns[order]
    error = np.abs((recv - recv[0]) - (logged - logged[0])) * 1e-6
    p50, p99 = np.percentile(error, [50.0, 99.0])
    return {"p50": float(p50), "p99": float(p99), "max": float(error.max())}


def bag_records(bag: Path, topics: Sequence[str]) -> dict[str, np.ndarray]:
    """The probe's record arrays (``<topic>/recv_ns``, ``/stamp_ns``, ``/tail``) from a bag: log
    time as the arrival, the header stamp, the last 4 payload bytes (``InductanceArray.sequence``)."""
    from mcap.reader import make_reader

    rows: dict[str, list[tuple[int, int, int]]] = {topic: [] for topic in topics}
    for path in sorted(bag.glob("*.mcap")):
        with path.open("rb") as handle:
            for _schema, channel, message in make_reader(handle).iter_messages(topics=list(topics)):
                sec, nanosec = _CDR_STAMP.unpack_from(message.data, 4)
                tail = int.from_bytes(message.data[-4:], "little")
                rows[channel.topic].append((message.log_time, sec * 1_000_000_000 + nanosec, tail))
    arrays: dict[str, np.ndarray] = {}
    for topic, table in rows.items():
        columns = np.array(table, dtype=np.int64).reshape(-1, 3).T
        arrays[f"{topic}/recv_ns"], arrays[f"{topic}/stamp_ns"], arrays[f"{topic}/tail"] = columns
    return arrays


def bag_stamps(bag: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """``(header_stamp_ns, log_time_ns)`` of every ``topic`` message in the bag's MCAP files."""
    records = bag_records(bag, [topic])
    return records[f"{topic}/stamp_ns"], records[f"{topic}/recv_ns"]


def _first_message_offset_s(bag: Path, log_ns: np.ndarray) -> float:
    """Seconds from the bag's start to the first of ``log_ns``."""
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    start_ns = info["starting_time"]["nanoseconds_since_epoch"]
    return max(0.0, (int(log_ns.min()) - start_ns) * 1e-9) if log_ns.size else 0.0


def run_player(bag: Path, duration_s: float, workdir: Path, timeout_s: float = 60.0) -> dict[str, Any]:
    """Replay ``/inductance`` of ``bag`` for ``duration_s`` with the player node; its timing error."""
    workdir.mkdir(parents=True, exist_ok=True)
    procs = _Processes(workdir, ros_environment())
    topic = CHAIN[0]
    recorded_stamps, recorded_log_ns = bag_stamps(bag, topic[0])
    offset_s = _first_message_offset_s(bag, recorded_log_ns) + 0.5
    procs.start("probe", _probe_command(workdir / "probe.npz", [topic]))
    procs.start("player", [sys.executable, "-m", "softinduct_ros.nodes.player", "--ros-args",
                           "-p", f"bag:={bag}", "-p", f"topics:=['{topic[0]}']", "-p", f"duration_s:={duration_s}",
                           "-p", "delay_s:=2.0", "-p", f"start_offset_s:={offset_s}"])
    try:
        player = procs.procs["player"]
        player.wait(timeout=timeout_s + duration_s)
        time.sleep(0.3)
    finally:
        codes = {**procs.stop(["player"]), **procs.stop(["probe"])}
    data = np.load(workdir / "probe.npz")
    recv, stamp = data[f"{topic[0]}/recv_ns"], data[f"{topic[0]}/stamp_ns"]
    log_of_stamp = dict(zip(recorded_stamps.tolist(), recorded_log_ns.tolist(), strict=True))
    known = np.array([int(v) in log_of_stamp for v in stamp], dtype=bool)
    logged = np.array([log_of_stamp[int(v)] for v in stamp[known]], dtype=np.int64)
    return {"messages": int(recv.size), "error_ms": playback_error_ms(recv[known], logged), "exit_codes": codes}
