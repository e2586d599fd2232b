"""The composed executable: argument parsing, node choice, and a real process stopped by SIGTERM.

The real process composes the recorder too, under the events executor: its callbacks take no
``MessageInfo`` (which that executor cannot deliver), so it records the other composed nodes'
topics (in-process: the bus hands it each message's CDR bytes) and closes its bag on either signal.
"""

from __future__ import annotations

import signal
from pathlib import Path

import pytest
import yaml
from ros_testing import PYTHON, ProcessGroup, probe_messages, ros_environment, wait_for

from softinduct_ros.bags.cdr import decode_scan
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.nodes.calibration import CalibrationNode
from softinduct_ros.nodes.composed import DEFAULT_SWITCH_INTERVAL_S, ExecutorKind, node_factories, parse_arguments
from softinduct_ros.nodes.ldc1614_reader import Ldc1614ReaderNode


def test_arguments_before_ros_args_choose_nodes_and_executor() -> None:
    parsed = parse_arguments(["--nodes", "ldc1614_reader,calibration", "--executor", "single",
                              "--ros-args", "--params-file", "x.yaml", "--intra-process", "off"])
    assert parsed.names == ["ldc1614_reader", "calibration"] and parsed.executor is ExecutorKind.SINGLE
    assert parsed.intra_process and parsed.switch_interval_s == DEFAULT_SWITCH_INTERVAL_S
    assert parsed.overrides == () and parsed.ros_arguments() == []
    assert parsed.periodic_on_executor  # the default: polls and ticks on the spinning thread
    assert not parse_arguments(["--nodes", "plant_sim", "--periodic", "thread"]).periodic_on_executor


def test_param_sets_one_node_parameter_after_the_parameter_files() -> None:
    parsed = parse_arguments(["--nodes", "plant_sim,recorder", "--param", "plant_sim:seed:=3",
                              "--param", "recorder:bag_name:=", "--ros-args", "--params-file", "x.yaml"])
    assert parsed.overrides == (("plant_sim", "seed", "3"), ("recorder", "bag_name", ""))
    assert parsed.ros_arguments() == ["--ros-args", "-p", "plant_sim:seed:=3", "-p", "recorder:bag_name:=''"]


@pytest.mark.parametrize(("rule", "reason"), [
    ("seed:=3", "write NODE:NAME:=VALUE"), ("plant_sim:seed", "write NODE:NAME:=VALUE"),
    ("controller:rate_hz:=5", "node 'controller' is not composed here")])
def test_a_malformed_param_or_one_for_another_node_is_refused(
        rule: str, reason: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        parse_arguments(["--nodes", "plant_sim", "--param", rule])
    assert reason in capsys.readouterr().err


@pytest.mark.parametrize("value", ["0", "2"])
def test_a_switch_interval_outside_its_range_is_refused(value: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        parse_arguments(["--nodes", "plant_sim", "--switch-interval-s", value])
    assert "give a value in [1e-05, 1] s" in capsys.readouterr().err


def test_events_is_the_default_executor() -> None:
    assert parse_arguments(["--nodes", "calibration"]).executor is ExecutorKind.EVENTS


@pytest.mark.parametrize(("choice", "executor", "expected"), [
    ("auto", "events", True), ("auto", "single", True), ("auto", "multi", False), ("off", "events", False),
    ("on", "single", True)])
def test_in_process_delivery_follows_the_choice_and_the_executor(choice: str, executor: str, expected: bool) -> None:
    parsed = parse_arguments(["--nodes", "calibration", "--executor", executor, "--intra-process", choice])
    assert parsed.intra_process is expected


def test_in_process_delivery_is_refused_with_the_multi_threaded_executor(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        parse_arguments(["--nodes", "calibration", "--executor", "multi", "--intra-process", "on"])
    assert "needs a single-threaded executor" in capsys.readouterr().err


def test_factories_are_the_node_classes_in_order() -> None:
    assert node_factories(["ldc1614_reader", "calibration"]) == [Ldc1614ReaderNode, CalibrationNode]


def test_an_unknown_node_is_refused_with_the_known_ones() -> None:
    with pytest.raises(ValueError, match="unknown node 'valves'; choose from plant_sim"):
        node_factories(["valves"])


def test_a_repeated_node_is_refused() -> None:
    with pytest.raises(ValueError, match="only once"):
        node_factories(["calibration", "calibration"])


@pytest.mark.ros
@pytest.mark.parametrize("stop_signal", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_composed_nodes_talk_to_each_other_and_other_processes_and_stop_cleanly(
        tmp_path: Path, stop_signal: signal.Signals) -> None:
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump({
        "ldc1614_reader": {"ros__parameters": {"sample_rate_hz": 200.0, "sim_inductance_h": [4.0e-6, 5.0e-6]}},
        "calibration": {"ros__parameters": {"diagnostics_period_s": 0.5}},
        "recorder": {"ros__parameters": {"output_dir": str(tmp_path), "bag_name": "bag",
                                         "topics": ["/inductance", "/actuator_lengths"]}}}))
    group = ProcessGroup(tmp_path, ros_environment())
    try:
        composed = group.start([PYTHON, "-m", "softinduct_ros.nodes.composed", "--nodes",
                                "ldc1614_reader,calibration,recorder", "--executor", "events", "--ros-args",
                                "--params-file", str(params)], "composed")
        assert wait_for(lambda: "calibrating" in group.log(composed), 30.0), group.log(composed)
        # /actuator_lengths exists only if the reader's scans reached calibration inside the process.
        messages = probe_messages(group, 3.0, "/actuator_lengths:softinduct_msgs/msg/ActuatorLengthArray:sensor")
        assert messages, group.log(composed)
        assert all(m["msg"]["valid"] == [True, True] for m in messages)
        assert group.stop(composed, stop_signal) == 0, group.log(composed)
        assert "ERROR" not in group.log(composed), group.log(composed)
    finally:
        group.close()
    with BagReader(tmp_path / "bag") as bag:
        counts = {name: topic.message_count for name, topic in bag.topics.items()}
        scans = [(m.log_time_ns, decode_scan(m.data)) for m in bag.messages() if m.topic == "/inductance"]
    assert counts.get("/inductance", 0) > 100 and counts.get("/actuator_lengths", 0) > 100, counts
    log_times = [log_time for log_time, _ in scans]
    assert log_times == sorted(log_times)
    # recorded in-process: the bytes are the reader's messages, serialised by the bus
    assert all(scan.channel_names == ["muscle_1", "muscle_2"] for _, scan in scans)
    assert all(scan.inductance_h.tolist() == pytest.approx([4.0e-6, 5.0e-6], rel=1e-3) for _, scan in scans)
