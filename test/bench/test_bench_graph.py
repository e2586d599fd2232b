"""The graph benchmark's analysis (pure numpy on synthetic probe records) and process grouping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from softinduct_ros.bench import graph
from softinduct_ros.bench.graph import (
    CHAIN,
    Deployment,
    GraphConfig,
    chain_figures,
    hop_loss,
    jitter_p99_ms,
    latency_ms,
    plant_real_time_fraction,
)

MS = 1_000_000


def test_latency_uses_the_first_arrival_of_each_stamp() -> None:
    stamps = np.array([0, 0, 10 * MS])
    recv = np.array([2 * MS, 6 * MS, 13 * MS])  # stamp 0 repeated later at a fixed rate
    assert latency_ms(recv, stamps)["max"] == pytest.approx(3.0)


def test_latency_of_nothing_is_nan() -> None:
    assert np.isnan(latency_ms(np.array([], dtype=np.int64), np.array([], dtype=np.int64))["p50"])


def test_jitter_of_a_perfect_clock_is_zero() -> None:
    assert jitter_p99_ms(np.arange(100) * MS, 1000.0) == pytest.approx(0.0, abs=1e-9)


def test_jitter_sees_a_late_message() -> None:
    recv = np.arange(100) * MS
    recv[50] += MS // 2
    assert jitter_p99_ms(recv, 1000.0) == pytest.approx(0.5, abs=0.01)


def test_a_plant_in_real_time_publishes_at_its_rate_and_a_starved_one_less() -> None:
    window = (1000 * MS, 3000 * MS)  # 2 s
    in_time = np.arange(0, 4000) * MS  # 1 kHz for 4 s
    assert plant_real_time_fraction(in_time, window, 1000.0) == pytest.approx(1.0)
    starved = np.arange(0, 4000, 3) * MS  # a third of the periods published
    assert plant_real_time_fraction(starved, window, 1000.0) == pytest.approx(1 / 3, abs=0.01)


def test_hop_loss_counts_stamps_missing_downstream() -> None:
    assert hop_loss(np.array([1, 2, 3, 4]), np.array([1, 3])) == 2


def _records(n: int, drop_at: dict[str, int], hop_ms: float = 0.25) -> dict[str, np.ndarray]:
    stamps = np.arange(n, dtype=np.int64) * MS + 10 * MS
    data = {}
    for hop, (topic, _, _) in enumerate(CHAIN, start=1):
        keep = np.ones(n, dtype=bool)
        if topic in drop_at:
            keep[drop_at[topic]] = False
        stamps = stamps[keep[: stamps.size]] if topic in drop_at else stamps
        data[f"{topic}/stamp_ns"] = stamps
        data[f"{topic}/recv_ns"] = stamps + int(hop * hop_ms * MS)
        data[f"{topic}/tail"] = np.arange(stamps.size, dtype=np.int64)
    return data


def test_chain_figures_find_the_hops_and_a_lost_setpoint() -> None:
    data = _records(200, {"/pressure_setpoint": 50})
    figures = chain_figures(data, (0, 400 * MS), GraphConfig())
    assert figures["e2e_latency_ms"]["p50"] == pytest.approx(5 * 0.25)
    assert figures["middleware_limit_ms"]["p50"] == pytest.approx(5 * 0.25)
    assert figures["lost_messages"]["/joint_estimate -> /pressure_setpoint"] == 1
    assert figures["e2e_lost_messages"] == 1


def test_a_fixed_rate_controller_hop_is_not_counted_as_loss() -> None:
    data = _records(200, {"/pressure_setpoint": 50})
    figures = chain_figures(data, (0, 400 * MS), GraphConfig(control_rate_hz=250.0))
    assert "/joint_estimate -> /pressure_setpoint" not in figures["lost_messages"]


@pytest.mark.parametrize("deployment", list(Deployment))
def test_every_node_runs_exactly_once(deployment: Deployment) -> None:
    groups = GraphConfig(deployment=deployment).process_groups()
    nodes = [node for group in groups for node in group]
    assert sorted(nodes) == sorted(set(nodes)) and "pneumatics" in nodes and "recorder" in nodes


def test_composed_runs_the_chain_in_one_process() -> None:
    groups = GraphConfig(deployment=Deployment.COMPOSED).process_groups()
    assert ["ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics"] in groups


def test_all_in_one_runs_every_node_in_one_composed_process_with_the_chosen_switch_interval(tmp_path: Path) -> None:
    config = GraphConfig(deployment=Deployment.ALL_IN_ONE, switch_interval_s=0.005)
    (group,) = config.process_groups()
    command = graph._command(group, config, tmp_path / "params.yaml")
    assert command[command.index("--nodes") + 1] == ",".join(graph.GRAPH_NODES)
    assert command[command.index("--switch-interval-s") + 1] == "0.005"
    assert "--switch-interval-s" not in graph._command(group, GraphConfig(deployment=Deployment.ALL_IN_ONE),
                                                       tmp_path / "params.yaml")


def test_a_realtime_run_puts_the_chain_above_the_recorder_and_leaves_the_plant_alone(tmp_path: Path) -> None:
    config = GraphConfig(deployment=Deployment.PER_PROCESS, realtime_priority=50)

    def priority(node: str) -> str | None:
        command = graph._command([node], config, tmp_path / "params.yaml")
        return command[command.index("--realtime-priority") + 1] if "--realtime-priority" in command else None

    assert [priority(node) for node in graph.CHAIN_NODES] == ["50"] * len(graph.CHAIN_NODES)
    assert priority("recorder") == "40"
    assert priority("plant_sim") is None and priority("reference") is None
