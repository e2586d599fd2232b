"""``softinduct bench``: the graph against its physical limits and baselines, in one run.

Sections (each a list of figures with unit, configuration, and where one exists a baseline
measured in the same run and the ratio):

- ``graph``: the revolute graph (:mod:`.graph`) per deployment at 1 kHz sensing and control, and
  the seed's 250 Hz control loop with every node in its own process, before/after
  ``pneumatics.publish_on_setpoint``; end-to-end latency vs hops x the one-hop floor, loss,
  jitter, CPU; the executors compared on the composed chain; the 250 Hz loop against a chain of
  minimal relay processes with the same hops and scheduling (the floor of rclpy and DDS alone);
- ``reader``: scan rate vs the datasheet limit for 1/2/4 channels (driver on the emulated bus,
  :mod:`.ldc1614`, and through the node), bus transfers per scan, the isolated one-hop latency;
- ``recorder``: write path msg/s and MB/s (:mod:`.bag_writer`, vs rosbags' writer) and what the
  node recorded in the graph run, with loss against the probe; ``bag reprocess`` throughput
  (:mod:`.reprocess`);
- ``models``: bellows fast path vs reference (:mod:`.bellows`), simulator real-time factors (:mod:`.sim`),
  per-message core cost (:mod:`.pipeline`), serialising for an in-process recorder vs rclpy
  (:mod:`softinduct_ros.nodes.serialization_bench`, in a child process).

Pure (no rclpy): ROS runs in child processes.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from softinduct_ros.bench import bag_writer, bellows, graph, ldc1614, pipeline, reprocess, sim
from softinduct_ros.bench.graph import Deployment, GraphConfig
from softinduct_ros.bench.machine import describe_machine, host_speed, load_average
from softinduct_ros.errors import ConfigurationError

__all__ = ["QUICK_GRAPH_KEYS", "REQUIRED_KEYS", "SECTIONS", "SUSTAINED_FRACTION", "SuiteOptions", "bag_summary", "best_run", "figure",
           "graph_configs", "main", "plant_kept_real_time", "print_table", "run_suite", "sustained", "write_json"]

SECTIONS = ("graph", "reader", "recorder", "models")
REQUIRED_KEYS = ("e2e_latency_p50_ms", "e2e_latency_p99_ms", "e2e_lost_messages", "graph_cpu_cores",
                 "recorder_msgs_per_s", "deployment")
#: A run sustains its rate at this fraction of the requested scan rate (the loss targets need it).
SUSTAINED_FRACTION = 0.95
TARGETS = {"best_e2e_p99_ms": 2.0, "best_graph_cpu_cores": 1.0, "per_process_250hz_e2e_p99_ms": 5.0,
           "recorder_msgs_per_s": 20_000.0}


#: ``--quick``'s graph runs: one per figure the issue asks for (best deployment at 1 kHz, the
#: executors compared on the composed chain, every node its own process at 1 kHz and at the seed's
#: 250 Hz loop); the same-run design pairs and the launch files' rates need the full run.
QUICK_GRAPH_KEYS = ("all_in_one_events", "composed_events", "composed_single", "per_process",
                    "per_process_250hz_sensing_rt")


@dataclass(frozen=True)
class SuiteOptions:
    """What to run: ``quick`` shortens every section; ``duration_s`` overrides the graph window;
    ``graph_keys`` (keys of :func:`graph_configs`) limits the graph runs (empty: all)."""

    quick: bool = False
    duration_s: float | None = None
    sections: tuple[str, ...] = SECTIONS
    workdir: Path | None = None
    graph_keys: tuple[str, ...] = ()

    @property
    def graph_duration_s(self) -> float:
        """Measurement window of each graph run, s."""
        return self.duration_s if self.duration_s is not None else (5.0 if self.quick else 60.0)


def graph_configs(options: SuiteOptions) -> dict[str, GraphConfig]:
    """The measured graph configurations by key (1 kHz best-deployment candidates first)."""
    base = GraphConfig(duration_s=options.graph_duration_s, warmup_s=1.0 if options.quick else 3.0)
    seed = replace(base, deployment=Deployment.PER_PROCESS, control_rate_hz=250.0)
    configs = {
        "composed_events": base,
        "composed_single": replace(base, executor="single"),
        "composed_events_dds": replace(base, intra_process=False),  # baseline: no in-process delivery
        "all_in_one_events": replace(base, deployment=Deployment.ALL_IN_ONE),  # every node in one process
        # baseline: the reader's polls and the plant's ticks on threads of their own (before run M)
        "all_in_one_events_threads": replace(base, deployment=Deployment.ALL_IN_ONE, periodic="thread"),
        "per_process": replace(base, deployment=Deployment.PER_PROCESS),
        "per_process_250hz_fixed": replace(seed, publish_on_setpoint=False),
        "per_process_250hz_on_setpoint": seed,
        # the seed's rates (sensing 1 kHz, control 250 Hz) with the chain under SCHED_FIFO 50
        "per_process_250hz_on_setpoint_rt": replace(seed, realtime_priority=50),
        # the whole loop at the seed's control rate: sensing 250 Hz too, one control cycle per estimate
        "per_process_250hz_sensing": replace(seed, sense_rate_hz=250.0, control_rate_hz=0.0),
        # the same with the chain under SCHED_FIFO 50 and the recorder at 40 (--realtime-priority)
        "per_process_250hz_sensing_rt": replace(seed, sense_rate_hz=250.0, control_rate_hz=0.0,
                                                realtime_priority=50),
        # revolute_sim.yaml's rates (sense 500 Hz, control 250 Hz): the launch files' default deployment
        "launch_per_process_500hz": replace(seed, sense_rate_hz=500.0),
        "launch_composed_500hz": replace(base, sense_rate_hz=500.0, control_rate_hz=250.0),
        "launch_all_in_one_500hz": replace(base, deployment=Deployment.ALL_IN_ONE, sense_rate_hz=500.0,
                                           control_rate_hz=250.0),  # launch/revolute_sim_all_in_one.launch.yaml
    }
    if options.quick and not options.graph_keys:
        return {key: configs[key] for key in QUICK_GRAPH_KEYS}
    # the GIL switch interval of the composed processes at 0.5 ms instead of Python's 5 ms
    configs["all_in_one_events_switch_0_5ms"] = replace(configs["all_in_one_events"], switch_interval_s=0.0005)
    configs["launch_all_in_one_500hz_switch_0_5ms"] = replace(configs["launch_all_in_one_500hz"],
                                                              switch_interval_s=0.0005)
    configs["composed_multi"] = replace(base, executor="multi")
    configs["composed_events_threads"] = replace(base, periodic="thread")
    configs["launch_all_in_one_500hz_threads"] = replace(configs["launch_all_in_one_500hz"], periodic="thread")
    configs["launch_composed_500hz_dds"] = replace(configs["launch_composed_500hz"], intra_process=False)
    # the previous observer: a probe process on every chain topic (what an extra subscriber costs)
    configs["composed_events_probe"] = replace(base, observer=graph.Observer.PROBE)
    configs["per_process_single"] = replace(base, deployment=Deployment.PER_PROCESS_COMPOSED, executor="single")
    # baseline: every node under SingleThreadedExecutor (the console scripts' executor until 2026-12-15)
    configs["per_process_single_250hz_sensing"] = replace(configs["per_process_250hz_sensing"],
                                                          deployment=Deployment.PER_PROCESS_COMPOSED, executor="single")
    if options.graph_keys:
        unknown = set(options.graph_keys) - set(configs)
        if unknown:
            raise ConfigurationError(f"graph configurations {sorted(unknown)} unknown; choose from {', '.join(configs)}")
        return {key: configs[key] for key in options.graph_keys}
    return configs


_BEST_CANDIDATES = ("all_in_one_events", "all_in_one_events_threads", "all_in_one_events_switch_0_5ms",
                    "composed_events", "composed_events_threads", "composed_single", "composed_events_dds",
                    "composed_multi", "per_process", "per_process_single")
#: the seed's 250 Hz control loop with every node in its own process (the per-process target)
_SEED_LOOP_CANDIDATES = ("per_process_250hz_fixed", "per_process_250hz_on_setpoint", "per_process_250hz_on_setpoint_rt",
                         "per_process_250hz_sensing", "per_process_250hz_sensing_rt")
_LAUNCH_CANDIDATES = ("launch_per_process_500hz", "launch_composed_500hz", "launch_all_in_one_500hz",
                      "launch_all_in_one_500hz_threads", "launch_all_in_one_500hz_switch_0_5ms")


def figure(name: str, value: float, unit: str, config: str, baseline: float | None = None,
           baseline_name: str = "") -> dict[str, Any]:
    """One figure; ``ratio = value / baseline`` when a baseline is given."""
    item: dict[str, Any] = {"name": name, "value": value, "unit": unit, "config": config}
    if baseline is not None:
        item |= {"baseline": baseline, "baseline_name": baseline_name,
                 "ratio": value / baseline if baseline else math.nan}
    return item


def _quiet(call: Callable[[], Any]) -> tuple[Any, str]:
    """Run a benchmark's ``main`` capturing its printed table."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        result = call()
    return result, buffer.getvalue()


# --- graph -------------------------------------------------------------------------------------------


def _graph_figures(key: str, run: dict[str, Any]) -> list[dict[str, Any]]:
    e2e, floor, config = run["e2e_latency_ms"], run["one_hop_latency_ms"], f"{key}: {run['config']}"
    figures = [figure(f"{key} e2e latency {q}", e2e[q], "ms", config, run["middleware_limit_ms"][q],
                      f"{run['hops']} hops x one-hop {q} (same run)") for q in ("p50", "p99")]
    figures += [figure(f"{key} e2e latency {q}", e2e[q], "ms", config) for q in ("p99_9", "max")]
    figures += [figure(f"{key} one-hop latency (/inductance) {q}", floor[q], "ms", config) for q in ("p50", "p99")]
    figures.append(figure(f"{key} e2e lost messages", run["e2e_lost_messages"], "messages", config))
    figures.append(figure(f"{key} scan rate", run["scan_rate_hz"], "Hz", config,
                          run["topics"]["/inductance"]["nominal_rate_hz"], "requested"))
    for topic, stats in run["topics"].items():
        figures.append(figure(f"{key} {topic} jitter p99", stats["jitter_p99_ms"], "ms", config))
    figures.append(figure(f"{key} plant real-time fraction", run["plant_real_time_fraction"], "", config, 1.0,
                          "real time"))
    figures.append(figure(f"{key} graph CPU", run["graph_cpu_cores"], "cores", config, 1.0, "one core"))
    figures += [figure(f"{key} CPU {label}", cores, "cores", config)
                for label, cores in run["process_cpu_cores"].items()]
    scans_per_s = max(run["scan_rate_hz"], 1e-9)
    figures += [figure(f"{key} CPU per scan {label}", 1e6 * cores / scans_per_s, "us", config)
                for label, cores in run["process_cpu_cores"].items()]
    figures.append(figure(f"{key} machine busy (all processes)", run["machine_busy_cores"], "cores", config,
                          float(describe_machine()["cpu_count"]), "CPU count"))
    return figures


def _host_speed_figures(key: str, config: str, speed: dict[str, float],
                        at_start: dict[str, float] | None) -> list[dict[str, Any]]:
    """The host's speed just before a run (:func:`~softinduct_ros.bench.machine.host_speed`), against
    its reading at the suite's start: a ratio above 1 says the host, not the code, got slower."""
    names = {"python_us_per_1000": ("host Python workload", "us/1000"), "wakeup_cpu_us": ("host wake-up CPU", "us")}
    return [figure(f"{key} {name}", speed[field], unit, f"{key}: {config}",
                   at_start[field] if at_start else None, "at the suite's start")
            for field, (name, unit) in names.items()]


def _executor_figures(runs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    base = runs.get("composed_single")
    figures = []
    for key in ("composed_events", "composed_multi"):
        if key in runs and base is not None:
            figures.append(figure(f"executor {key.split('_')[1]}: composed e2e p99",
                                  runs[key]["e2e_latency_ms"]["p99"], "ms", runs[key]["config"],
                                  base["e2e_latency_ms"]["p99"], "SingleThreadedExecutor (same run)"))
    return figures


#: (subject, configuration, its baseline, what the baseline changes) pairs measured in one run
_PAIRS = (
    ("in-process delivery", "composed_events", "composed_events_dds", "the same chain through DDS"),
    ("in-process delivery", "launch_composed_500hz", "launch_composed_500hz_dds", "the same chain through DDS"),
    ("periodic work on the spinning thread", "all_in_one_events", "all_in_one_events_threads",
     "reader polls and plant ticks on threads of their own"),
    ("periodic work on the spinning thread", "composed_events", "composed_events_threads",
     "reader polls on a thread of its own"),
    ("periodic work on the spinning thread", "launch_all_in_one_500hz", "launch_all_in_one_500hz_threads",
     "reader polls and plant ticks on threads of their own"),
)


def _pair_figures(runs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Each design change against the same configuration without it (same run)."""
    figures = []
    for subject, on_key, off_key, what in _PAIRS:
        on, off = runs.get(on_key), runs.get(off_key)
        if on is None or off is None:
            continue
        baseline, name = f"{off_key}: {what} (same run)", f"{subject} {on_key}"
        figures += [figure(f"{name}: e2e p99", on["e2e_latency_ms"]["p99"], "ms", on["config"],
                           off["e2e_latency_ms"]["p99"], baseline),
                    figure(f"{name}: scan rate", on["scan_rate_hz"], "Hz", on["config"], off["scan_rate_hz"], baseline),
                    figure(f"{name}: lost messages", on["e2e_lost_messages"], "messages", on["config"],
                           off["e2e_lost_messages"], baseline),
                    figure(f"{name}: graph CPU", on["graph_cpu_cores"], "cores", on["config"],
                           off["graph_cpu_cores"], baseline)]
    return figures


def _relay_floor_figures(options: SuiteOptions, configs: dict[str, GraphConfig], runs: dict[str, dict[str, Any]],
                         workdir: Path) -> list[dict[str, Any]]:
    """Each per-process 250 Hz loop against a chain of minimal relays (same hops, scan rate and
    scheduling, measured after it in the same run): what its five nodes add to rclpy and DDS alone.
    The relay run is kept with the loop's run (``relay_chain``)."""
    figures: list[dict[str, Any]] = []
    floors: dict[tuple[float, int], dict[str, Any]] = {}
    for key in (k for k in _SEED_LOOP_CANDIDATES if k in runs):
        setting = rate_hz, priority = configs[key].sense_rate_hz, configs[key].realtime_priority
        if setting not in floors:
            print(f"graph: relay chain at {rate_hz:g} Hz, priority {priority}, load average "
                  f"{load_average()[0]:.2f}", flush=True)
            floor = floors[setting] = graph.run_relay_chain(rate_hz, options.graph_duration_s,
                                                            workdir / f"relay_chain_{rate_hz:g}hz_{priority}",
                                                            realtime_priority=priority)
            figures += [figure(f"relay chain {rate_hz:g} Hz prio {priority} e2e latency {q}",
                               floor["e2e_latency_ms"][q], "ms", floor["config"]) for q in ("p50", "p99")]
        relay = runs[key]["relay_chain"] = floors[setting]
        figures += [figure(f"{key} e2e latency {q} vs minimal relays", runs[key]["e2e_latency_ms"][q], "ms",
                           runs[key]["config"], relay["e2e_latency_ms"][q],
                           f"{relay['config']}, {relay['hops']} hops (same run)") for q in ("p50", "p99")]
    return figures


def run_graph_section(
    options: SuiteOptions, workdir: Path, host_speed_at_start: dict[str, float] | None = None
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Every graph configuration, each with the host's speed just before it (against
    ``host_speed_at_start``), then the per-process loops' relay-chain floor; returns the runs by
    key and their figures."""
    runs: dict[str, dict[str, Any]] = {}
    figures: list[dict[str, Any]] = []
    configs = graph_configs(options)
    for key, config in configs.items():
        print(f"graph: {key} ({config.name}), load average {load_average()[0]:.2f}", flush=True)
        speed = host_speed()
        runs[key] = graph.run_graph(config, workdir / key) | {"host_speed": speed}
        figures += _graph_figures(key, runs[key]) + _host_speed_figures(key, config.name, speed, host_speed_at_start)
    figures += _relay_floor_figures(options, configs, runs, workdir)
    return runs, figures + _executor_figures(runs) + _pair_figures(runs)


def sustained(run: dict[str, Any]) -> bool:
    """The run scanned at >= SUSTAINED_FRACTION of its requested rate (a starved reader loses nothing
    because it produces fewer scans: zero loss means something only at the requested rate)."""
    return run["scan_rate_hz"] >= SUSTAINED_FRACTION * run["topics"]["/inductance"]["nominal_rate_hz"]


def plant_kept_real_time(run: dict[str, Any]) -> bool:
    """The simulated plant kept real time (>= SUSTAINED_FRACTION of its messages, see
    :func:`~softinduct_ros.bench.graph.plant_real_time_fraction`): a chain given the cores a starved
    plant needed runs a loop that is not closed in real time. Unknown (a probe run) is not kept."""
    return run.get("plant_real_time_fraction", math.nan) >= SUSTAINED_FRACTION


def _lossless(run: dict[str, Any]) -> bool:
    return run["e2e_lost_messages"] == 0 and sustained(run) and plant_kept_real_time(run)


def best_run(runs: dict[str, dict[str, Any]], keys: Sequence[str] = _BEST_CANDIDATES) -> str | None:
    """Of ``keys`` (default: the 1 kHz deployments), a lossless run at the requested scan rate before
    any other, then the lowest e2e p99 (a raw loss count would favour a run that produced fewer scans)."""
    candidates = [key for key in keys if key in runs]
    if not candidates:
        return None
    return min(candidates, key=lambda k: (not _lossless(runs[k]), runs[k]["e2e_latency_ms"]["p99"]))


# --- reader ------------------------------------------------------------------------------------------


def run_reader_section(options: SuiteOptions, workdir: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Driver scan rate vs the datasheet (emulated bus), then the node alone for 1/2/4 channels."""
    driver, _ = _quiet(lambda: ldc1614.run(n_scans=300 if options.quick else 2000))
    figures = []
    for fig in driver.values():
        n = fig["channels"]
        config = f"driver on the emulated bus, {n} channel(s), RCOUNT {fig['rcount']}, 1 kHz requested"
        figures.append(figure(f"reader driver {n} ch scan rate", fig["achieved_scan_rate_hz"], "Hz", config,
                              fig["datasheet_scan_rate_hz"], "datasheet scan rate of the configuration"))
        figures.append(figure(f"reader driver {n} ch bus transfers per scan", fig["transfers_per_scan"], "transfers",
                              config, fig["minimum_transfers_per_scan"], "minimum (MSB + LSB per channel)"))
        figures.append(figure(f"reader driver {n} ch I2C time per scan at 400 kHz",
                              fig["i2c_time_per_scan_us_400khz"], "us", config, 1e6 / fig["datasheet_scan_rate_hz"],
                              "scan period"))
        figures.append(figure(f"reader driver {n} ch Python cost per scan", fig["python_cost_per_scan_us"], "us",
                              config, 1e6 / fig["datasheet_scan_rate_hz"], "scan period"))
    nodes = {}
    for n in (1, 2, 4):
        node = graph.run_reader(n, 1000.0, 2.0 if options.quick else 15.0, workdir / f"reader_{n}ch")
        nodes[n] = node
        config = f"ldc1614_reader node alone, {n} channel(s), 1 kHz, own process; load {node['load_average'][0]:.2f}"
        datasheet = driver[f"channels_{n}"]["datasheet_scan_rate_hz"]
        figures.append(figure(f"reader node {n} ch scan rate", node["scan_rate_hz"], "Hz", config, datasheet,
                              "datasheet scan rate of the configuration"))
        figures.append(figure(f"reader node {n} ch sequence gaps", node["sequence_gaps"], "messages", config))
        figures.append(figure(f"reader node {n} ch CPU", node["reader_cpu_cores"], "cores", config))
        figures += [figure(f"one hop (reader -> probe, {n} ch) {q}", node["one_hop_latency_ms"][q], "ms", config)
                    for q in ("p50", "p99")]
    return {"driver": driver, "node": nodes}, figures


# --- recorder ----------------------------------------------------------------------------------------


def bag_summary(bag: Path) -> dict[str, Any]:
    """Messages, duration, bytes and per-topic counts of a rosbag2 bag folder."""
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    duration_s = info["duration"]["nanoseconds"] * 1e-9
    size = sum(p.stat().st_size for p in bag.iterdir() if p.suffix == ".mcap")
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
    return {"messages": info["message_count"], "duration_s": duration_s, "bytes": size, "topic_counts": counts}


def recorder_node_figures(run: dict[str, Any], key: str) -> list[dict[str, Any]]:
    """What the recorder node wrote in a graph run, and the ``/inductance`` scans it missed (gaps in
    the recorded scans' sequence numbers, which the reader increments per published scan)."""
    bag = Path(run["bag"])
    summary = bag_summary(bag)
    sequence = np.unique(graph.bag_records(bag, ["/inductance"])["/inductance/tail"])
    spanned = int(sequence[-1] - sequence[0] + 1) if sequence.size else 0
    missed = spanned - int(sequence.size)
    config = f"recorder node in the graph run {key} (all topics, zstd)"
    rate = summary["messages"] / max(summary["duration_s"], 1e-9)
    return [figure("recorder node msg/s in the graph", rate, "msg/s", config),
            figure("recorder node MB/s in the graph (file)", summary["bytes"] / max(summary["duration_s"], 1e-9) / 1e6,
                   "MB/s", config),
            figure("recorder node /inductance scans missed", missed, "messages", config, float(spanned),
                   "scans the reader published while the recorder ran (sequence numbers)")]


def run_recorder_section(options: SuiteOptions, runs: dict[str, dict[str, Any]]) -> tuple[dict[str, Any], list]:
    """Write path vs rosbags, then the node's recording of the best graph run."""
    n_messages = 20_000 if options.quick else 200_000
    result, _ = _quiet(lambda: bag_writer.main(n_messages))
    figures = []
    for chunks in ("zstd", "none"):
        ours, theirs = result[chunks]["softinduct"], result[chunks]["rosbags"]
        config = f"BagWriter write path, {n_messages} messages, mean {result['mean_payload_bytes']:.0f} B, {chunks}"
        figures.append(figure(f"recorder write path msg/s ({chunks})", ours["msg_per_s"], "msg/s", config,
                              theirs["msg_per_s"], "rosbags Writer (same run)"))
        figures.append(figure(f"recorder write path MB/s ({chunks})", ours["mb_per_s"], "MB/s", config,
                              theirs["mb_per_s"], "rosbags Writer (same run)"))
    stall = result["flush_stall"]
    figures.append(figure("recorder flush time on the caller's thread", stall["no_wait"]["max_ms"], "ms",
                          "BagWriter.flush(wait=False), longest of 10 flushes of 6,000 messages (1 s at 1 kHz), zstd",
                          stall["wait"]["max_ms"], "flush(wait=True), same run"))
    key = best_run(runs)
    if key is not None and runs[key]["bag"]:
        figures += recorder_node_figures(runs[key], key)
    return result, figures + reprocess_figures(options)


def reprocess_figures(options: SuiteOptions) -> list[dict[str, Any]]:
    """``bag reprocess`` on a synthetic 1 kHz 4-channel bag (:mod:`.reprocess`): throughput, 1 h extrapolated."""
    run = reprocess.run(seconds=2.0 if options.quick else 30.0)
    config = f"bag reprocess, synthetic {run['scans']} scans at 1 kHz, 4 channels + pressures, revolute defaults"
    figures = [figure("bag reprocess throughput", run["input_msgs_per_s"], "msg/s", config),
               figure("bag reprocess 1 h at 1 kHz (extrapolated)", run["hour_at_1khz_s"], "s", config,
                      reprocess.TARGET_S, "target")]
    return figures + [figure(f"bag reprocess {stage}", us, "us/scan", config)
                      for stage, us in run["stages_us_per_scan"].items()]


def run_player_section(options: SuiteOptions, runs: dict[str, dict[str, Any]], workdir: Path) -> list[dict[str, Any]]:
    """Replay the best graph run's ``/inductance`` with the player node: arrival vs recorded timing."""
    key = best_run(runs)
    if key is None or not runs[key]["bag"]:
        return [figure("player timing error p99", math.nan, "ms", "not measured: no graph run with a bag")]
    played = graph.run_player(Path(runs[key]["bag"]), 2.0 if options.quick else 10.0, workdir / "player")
    config = (f"player node replaying /inductance ({played['messages']} messages) of the {key} bag, "
              f"load {load_average()[0]:.2f}")
    return [figure(f"player timing error {q}", played["error_ms"][q], "ms", config) for q in ("p50", "p99", "max")]


# --- models ------------------------------------------------------------------------------------------


def run_models_section(options: SuiteOptions) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Bellows fast path vs reference, and the beds' real-time factors."""
    bellows_args = ["--pairs", "2", "--poses", "40", "--grid", "11"] if options.quick else []
    bellows_result, _ = _quiet(lambda: bellows.main(bellows_args))
    sim_result, _ = _quiet(lambda: sim.main(["--quick"] if options.quick else []))
    ref = bellows_result["reference_vs_fast"]
    figures = [figure("bellows fast path speed-up per circuit pose", ref["speedup_per_circuit_pose"], "x",
                      "bellows inductance: fast batched path vs adaptive reference (estimated per pose)")]
    for bed, rtf in sim_result["real_time_factor"].items():
        figures.append(figure(f"simulator real-time factor {bed}", rtf, "x real time",
                              f"in-process bed.step at 1 ms ({bed})", 1.0, "real time"))
    cores = pipeline.run(300 if options.quick else 3000)
    config = f"pure core per message, best of {cores['repeats']} x {cores['steps']} calls (bench.pipeline)"
    figures += [figure(f"{kind} {mode} per call", us, "us", config)
                for kind in ("estimator", "controller") for mode, us in cores[f"{kind}_us"].items()]
    figures.append(figure("lengths_from_scan per call", cores["lengths_from_scan_us"], "us", config))
    bellows_estimate = cores["bellows_estimate"]
    figures.append(figure("bellows estimate per scan (BellowsEstimator)", bellows_estimate["fast_us"], "us", config,
                          bellows_estimate["reference_us"], "estimate_bellows (vectorised reference)"))
    serialized = _serialization(2000 if options.quick else 20_000)
    config = f"CDR for an in-process recorder, best of {serialized['repeats']} x {serialized['calls']} (nodes.serialization_bench)"
    figures += [figure(f"serialise {name}", row["ours_us"], "us", config, row["rclpy_us"],
                       "rclpy serialize_message (same process)") for name, row in serialized["types"].items()]
    config = f"a message with its Header, best of {serialized['repeats']} x {serialized['calls']} (nodes.serialization_bench)"
    figures += [figure(f"build {name}", row["build_us"], "us", config, row["constructor_us"],
                       "rosidl-generated constructor (same process)") for name, row in serialized["types"].items()]
    return {"bellows": bellows_result, "sim": sim_result["real_time_factor"], "cores": cores,
            "serialization": serialized}, figures


def _serialization(calls: int) -> dict[str, Any]:
    """:mod:`softinduct_ros.nodes.serialization_bench` in a child process (it imports rclpy; this module
    does not)."""
    done = subprocess.run([sys.executable, "-m", "softinduct_ros.nodes.serialization_bench", str(calls), "--json"],
                          capture_output=True, text=True, timeout=300, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


# --- whole suite -------------------------------------------------------------------------------------


def _targets(runs: dict[str, dict[str, Any]], key: str | None, recorder_rate: float) -> list[dict[str, Any]]:
    targets = []
    if key is not None:
        best = runs[key]
        targets += [
            {"target": "best deployment: e2e p99 <= 2 ms at 1 kHz", "value": best["e2e_latency_ms"]["p99"],
             "met": best["e2e_latency_ms"]["p99"] <= TARGETS["best_e2e_p99_ms"], "config": key},
            {"target": "best deployment: zero loss at 1 kHz (at >= 95 % of the scan rate, the plant in real time)",
             "value": [best["e2e_lost_messages"], best["scan_rate_hz"], best.get("plant_real_time_fraction", math.nan)],
             "met": _lossless(best), "config": key},
            {"target": "whole graph <= 1 core", "value": best["graph_cpu_cores"],
             "met": best["graph_cpu_cores"] <= TARGETS["best_graph_cpu_cores"], "config": key}]
    for seed_key in _SEED_LOOP_CANDIDATES:
        if seed_key in runs:
            run = runs[seed_key]
            met = run["e2e_latency_ms"]["p99"] <= TARGETS["per_process_250hz_e2e_p99_ms"] and _lossless(run)
            sensing = run["topics"]["/inductance"]["nominal_rate_hz"]
            targets.append({"target": f"per process, {sensing:g} Hz sensing, 250 Hz control: e2e p99 <= 5 ms, "
                                      "zero loss, the plant in real time",
                            "value": [run["e2e_latency_ms"]["p99"], run["e2e_lost_messages"],
                                      run.get("plant_real_time_fraction", math.nan)],
                            "met": met, "config": seed_key})
    if not math.isnan(recorder_rate):
        targets.append({"target": "recorder >= 20,000 msg/s", "value": recorder_rate,
                        "met": recorder_rate >= TARGETS["recorder_msgs_per_s"], "config": "write path, zstd"})
    return targets


def _headline(runs: dict[str, dict[str, Any]], recorder: dict[str, Any] | None) -> dict[str, Any]:
    key = best_run(runs)
    best = runs.get(key) if key else None
    nan = math.nan
    launch = best_run(runs, _LAUNCH_CANDIDATES)
    return {
        "deployment": key or "not measured",
        "launch_deployment": launch or "not measured",
        "e2e_latency_p50_ms": best["e2e_latency_ms"]["p50"] if best else nan,
        "e2e_latency_p99_ms": best["e2e_latency_ms"]["p99"] if best else nan,
        "e2e_lost_messages": best["e2e_lost_messages"] if best else nan,
        "graph_cpu_cores": best["graph_cpu_cores"] if best else nan,
        "recorder_msgs_per_s": recorder["zstd"]["softinduct"]["msg_per_s"] if recorder else nan,
    }


def run_suite(options: SuiteOptions) -> dict[str, Any]:
    """Run the chosen sections; returns the JSON-ready result (headline keys, figures, details)."""
    workdir = options.workdir or Path("/tmp") / f"softinduct-bench-{time.strftime('%Y%m%d-%H%M%S')}"
    started = time.time()
    machine = describe_machine() | {"host_speed": host_speed()}
    runs: dict[str, dict[str, Any]] = {}
    details: dict[str, Any] = {}
    figures: list[dict[str, Any]] = []
    if "graph" in options.sections:
        runs, found = run_graph_section(options, workdir, machine["host_speed"])
        figures += found
    if "reader" in options.sections:
        details["reader"], found = run_reader_section(options, workdir)
        figures += found
    recorder = None
    if "recorder" in options.sections:
        recorder, found = run_recorder_section(options, runs)
        figures += found + run_player_section(options, runs, workdir)
    if "models" in options.sections:
        details["models"], found = run_models_section(options)
        figures += found
    headline = _headline(runs, recorder)
    return {**headline, "quick": options.quick, "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
            "elapsed_s": time.time() - started, "machine": machine, "load_average_end": list(load_average()),
            "host_speed_end": host_speed(),
            "targets": _targets(runs, best_run(runs), headline["recorder_msgs_per_s"]), "figures": figures,
            "graph_runs": runs, **details}


def _format(value: Any) -> str:
    if isinstance(value, float):
        return "n/a" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def print_table(result: dict[str, Any], stream: Any = None) -> None:
    """The figures as a table, then the targets."""
    write = (lambda line: print(line, file=stream)) if stream is not None else print
    machine = result["machine"]
    write(f"machine: {machine['cpu_count']} CPUs, Python {machine['python']}, rclpy "
          f"{machine['versions']['ros-rclpy']}, rmw_fastrtps_cpp {machine['versions']['ros-rmw-fastrtps-cpp']}, "
          f"load average at start {machine['load_average'][0]:.2f}, at end {result['load_average_end'][0]:.2f}")
    start, end = machine["host_speed"], result["host_speed_end"]
    write(f"host speed (larger is slower): Python workload {start['python_us_per_1000']:.1f} us/1000 at start, "
          f"{end['python_us_per_1000']:.1f} at end; wake-up CPU {start['wakeup_cpu_us']:.1f} / {end['wakeup_cpu_us']:.1f} us")
    write(f"{'figure':<58} {'value':>10} {'unit':<11} {'baseline':>10} {'ratio':>7}")
    for item in result["figures"]:
        write(f"{item['name']:<58} {_format(item['value']):>10} {item['unit']:<11} "
              f"{_format(item.get('baseline', '')):>10} {_format(item.get('ratio', '')):>7}")
    write(f"deployment (best at 1 kHz): {result['deployment']}; at the launch files' rates: "
          f"{result['launch_deployment']}")
    for target in result["targets"]:
        write(f"target {'MET   ' if target['met'] else 'MISSED'} {target['target']}: {target['value']} ({target['config']})")


def write_json(result: dict[str, Any], path: Path) -> Path:
    """Write ``result`` as JSON (NaN as null)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_json_safe(result), indent=1))
    return path


def _json_safe(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, float | np.floating):
        return None if math.isnan(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    """``python -m softinduct_ros.bench.suite [--quick]``: print the table and return the result."""
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(list(argv) if argv is not None else None)
    result = run_suite(SuiteOptions(quick=args.quick))
    print_table(result)
    return result


if __name__ == "__main__":
    main()
