"""``softinduct bag reprocess``: params files checked as the nodes check them, errors, and a live graph reproduced.

The end-to-end check records a real multi-process graph (the closed revolute loop composed in one
process: plant_sim, ldc1614_reader, calibration, joint_estimator, controller, pneumatics, reference;
the recorder in another), then reprocesses the bag with the very params file the graph ran with.
"""

from __future__ import annotations

import json
import re
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_cli_testkit import only_bag_command_fixture  # noqa: F401 (fixture)
from ros_testing import ProcessGroup, executable, wait_for

from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.bench.reprocess import write_synthetic_bag
from softinduct_ros.cli.main import main
from softinduct_ros.paramfile import read_node_parameters

pytestmark = pytest.mark.usefixtures("only_bag_command")


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """0.5 s of 4-channel scans at 200 Hz and pressures at 50 Hz."""
    return write_synthetic_bag(tmp_path_factory.mktemp("bags") / "small", 0.5, 200.0)


def _params(path: Path, document: dict) -> Path:
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    return path


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["bag", "reprocess", *argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_sections_apply_in_file_order_with_wildcards(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text("calibration:\n  ros__parameters: {range_margin_fraction: 0.05, offset_m: [0.3, 0.3]}\n"
                    "/**:\n  ros__parameters: {range_margin_fraction: 0.1}\n"
                    "joint_estimator:\n  ros__parameters: {range_margin_fraction: 0.2}\n", encoding="utf-8")
    assert read_node_parameters(path, "calibration") == {"range_margin_fraction": 0.1, "offset_m": [0.3, 0.3]}
    assert read_node_parameters(path, "joint_estimator") == {"range_margin_fraction": 0.2}


def test_default_parameters_reprocess_and_print_the_counts(small_bag: Path, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _run(capsys, str(small_bag), "-o", str(tmp_path / "out"), "--json")
    summary = json.loads(out)
    assert status == 0 and err == ""
    assert summary["scans"] == 100
    assert summary["copied"] == {"/inductance": 100, "/pressures": 25}
    assert set(summary["written"]) == {"/reprocessed/actuator_lengths", "/reprocessed/joint_estimate",
                                       "/reprocessed/joint_states"}


def test_prefix_option_names_the_topics(small_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _run(capsys, str(small_bag), "-o", str(tmp_path / "out"), "--prefix", "/trial_2")
    assert status == 0 and "/trial_2/joint_states: 100 (recomputed)" in out


def test_progress_bar_goes_to_stderr_when_asked(small_bag: Path, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _run(capsys, str(small_bag), "-o", str(tmp_path / "out"), "--progress")
    assert status == 0
    assert "] 100%  125/125 messages" in err and "125/125" not in out


@pytest.mark.parametrize(("document", "match"), [
    ({"calibration": {"ros__parameters": {"range_margin_fraction": 0}}}, (r"calibration\.range_margin_fraction: 0 is "
     r"not a double \(write 0\.0")),
    ({"calibration": {"ros__parameters": {"range_margin_fraction": 1.5}}}, (r"calibration\.range_margin_fraction: "
     r"range_margin_fraction = 1\.5 is above its maximum 1\.0")),
    ({"/**": {"ros__parameters": {"slope_m_per_h": [-14680.0]}}}, r"calibration: .*slope_m_per_h has 1 entries for 2"),
    ({"joint_estimator": {"ros__parameters": {"mode": "prismatic"}}}, (r"joint_estimator\.mode: mode = 'prismatic' "
     r"is not one of revolute")),
    ({"joint_estimator": {"ros__parameters": {"joint_names": ["a", "b"]}}}, r"joint_names needs 1 name"),
    ({"joint_estimator": {"ros__parameters": {"rate_window": "5"}}}, (r"joint_estimator\.rate_window: '5' is not an? "
     r"integer")),
    ({"joint_estimator": "nothing"}, r"section 'joint_estimator' has no 'ros__parameters:'"),
])
def test_invalid_parameter_is_one_error_naming_file_and_key(small_bag: Path, tmp_path: Path, document: dict,
                                                             match: str, capsys: pytest.CaptureFixture[str]) -> None:
    params = _params(tmp_path / "bad.yaml", document)
    status, _, err = _run(capsys, str(small_bag), "--params", str(params), "-o", str(tmp_path / "out"))
    assert status == 1
    assert err.count("ERROR:") == 1 and str(params) in err, err
    assert len(re.findall(match, err)) == 1, err
    assert not (tmp_path / "out").exists()


def test_unknown_key_is_refused_as_the_node_refuses_it(small_bag: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    params = _params(tmp_path / "p.yaml", {"calibration": {"ros__parameters": {"slope_m_per_hh": [1.0]}}})
    status, _, err = _run(capsys, str(small_bag), "--params", str(params), "-o", str(tmp_path / "out"))
    assert status == 1 and err.count("ERROR:") == 1
    assert str(params) in err and "'slope_m_per_hh' (did you mean 'slope_m_per_h'?)" in err, err


@pytest.mark.parametrize("content", [b"calibration: [unclosed\n", b"\xff\xfe\x00binary", b"- a list\n"])
def test_unreadable_params_file_is_one_error(small_bag: Path, tmp_path: Path, content: bytes,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    params = tmp_path / "p.yaml"
    params.write_bytes(content)
    status, _, err = _run(capsys, str(small_bag), "--params", str(params), "-o", str(tmp_path / "out"))
    assert status == 1 and err.count("ERROR:") == 1 and str(params) in err and "Traceback" not in err


@pytest.mark.parametrize("damage", ["not_a_bag", "truncated", "missing"])
def test_bad_bag_is_one_error_line(small_bag: Path, tmp_path: Path, damage: str,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "bad.mcap"
    if damage == "not_a_bag":
        bag.write_text("hello\n")
    elif damage == "truncated":
        data = next(small_bag.glob("*.mcap")).read_bytes()
        bag.write_bytes(data[: len(data) // 2])
    status, out, err = _run(capsys, str(bag), "-o", str(tmp_path / "out"))
    assert status == 1 and out == ""
    assert err.count("ERROR:") == 1 and str(bag) in err and "Traceback" not in err, err


def test_revolute_without_pressures_warns(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_synthetic_bag(tmp_path / "in", 0.1, 100.0)
    with BagReader(bag) as reader, BagWriter(tmp_path / "scans_only") as writer:
        writer.add_topic("/inductance", reader.topics["/inductance"].msgtype)
        for message in reader.messages(["/inductance"]):
            writer.write(message.topic, message.data, message.log_time_ns)
    status, out, err = _run(capsys, str(tmp_path / "scans_only"), "-o", str(tmp_path / "out"))
    assert status == 0 and "10 of 10 estimates have an invalid component" in out
    assert "WARNING: no /pressures in the bag" in err


# ----------------------------------------------------------------------------- the live graph, reproduced

GRAPH_NODES = "plant_sim,ldc1614_reader,calibration,joint_estimator,controller,pneumatics,reference"
RECORDED = ["/inductance", "/pressures", "/actuator_lengths", "/joint_states", "/joint_estimate"]
GRAPH_S = 5.0


def _graph_parameters(config_dir: Path) -> dict:
    """The nodes' config files + revolute_sim.yaml, at 250 Hz so the loaded 2-core machine keeps up."""
    document: dict = {}
    for name in ("plant_sim", "ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics",
                 "reference", "revolute_sim"):
        for node, section in yaml.safe_load((config_dir / f"{name}.yaml").read_text()).items():
            document.setdefault(node, {"ros__parameters": {}})["ros__parameters"].update(section["ros__parameters"])
    overrides = {"plant_sim": {"publish_rate_hz": 250.0}, "ldc1614_reader": {"sample_rate_hz": 250.0},
                 "joint_estimator": {"sample_rate_hz": 250.0, "butterworth": True, "butterworth_cutoff_hz": 20.0,
                                     "fault_detection": False},  # else the sim's slack muscles flag often
                 "controller": {"rate_hz": 125.0},
                 "reference": {"start_delay_s": 0.5, "wait_for_subscribers": 0, "step_duration_s": 2.0}}
    for node, values in overrides.items():
        document[node]["ros__parameters"].update(values)
    return document


def _by_stamp(reader: BagReader, topic: str, fields: tuple[str, ...]) -> dict[int, tuple]:
    out = {}
    for _, msg in reader.decoded([topic]):
        out[msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec] = tuple(np.asarray(getattr(msg, f), float)
                                                                               for f in fields)
    return out


@pytest.mark.ros
def test_reprocessing_a_live_graph_recording_reproduces_its_lengths_and_estimates(
        processes: ProcessGroup, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    repo = Path(__file__).resolve().parents[2]
    params = _params(tmp_path / "graph.yaml", _graph_parameters(repo / "config"))
    recorder = processes.start([executable("recorder"), "--ros-args", "-p", f"output_dir:={tmp_path}",
                                "-p", "bag_name:=live", "-p", f"topics:={RECORDED}", "-p", "flush_interval_s:=0.5"],
                               "recorder")
    assert wait_for(lambda: "recording into" in processes.log(recorder), timeout_s=30), processes.log(recorder)
    graph = processes.start([executable("composed"), "--nodes", GRAPH_NODES, "--executor", "events", "--ros-args",
                             "--params-file", str(params)], "graph")
    assert wait_for(lambda: "calibrating" in processes.log(graph) or graph.poll() is not None, timeout_s=60)
    # the recorder discovers the topics one by one: the window starts once it records every one (on a
    # loaded machine that took seconds, and a window of the last 2 s missed the loop's steps)
    assert wait_for(lambda: all(f"recording {topic} (" in processes.log(recorder) for topic in RECORDED),
                    timeout_s=60), processes.log(recorder)[-3000:]
    time.sleep(GRAPH_S)
    assert graph.poll() is None, processes.log(graph)[-3000:]
    processes.stop(graph, signal.SIGINT)
    time.sleep(0.5)
    assert processes.stop(recorder, signal.SIGINT) == 0, processes.log(recorder)[-3000:]

    status, _out, err = _run(capsys, str(tmp_path / "live"), "--params", str(params), "-o", str(tmp_path / "re"))
    assert status == 0, err
    with BagReader(tmp_path / "re") as reader:
        live_l = _by_stamp(reader, "/actuator_lengths", ("length_m",))
        re_l = _by_stamp(reader, "/reprocessed/actuator_lengths", ("length_m",))
        live_j = _by_stamp(reader, "/joint_estimate", ("position", "velocity", "actuator_force_n"))
        re_j = _by_stamp(reader, "/reprocessed/joint_estimate", ("position", "velocity", "actuator_force_n"))
        first_pressure_ns = next(reader.messages(["/pressures"])).log_time_ns
    common = sorted(set(live_l) & set(re_l))
    assert len(common) >= 0.8 * GRAPH_S * 250 * 0.5, (len(live_l), len(re_l))  # generous: the machine is loaded
    # Lengths are a pure function of the scan: identical, bit for bit (NaN where invalid).
    for stamp in common:
        np.testing.assert_array_equal(live_l[stamp][0], re_l[stamp][0])
    # The estimate carries filter, rate and fault-monitor state and uses the latest pressure: compare once the
    # recorder has had the pressures for 0.5 s (it discovers topics one by one; the live estimator had them earlier).
    stamps = [s for s in sorted(set(live_j) & set(re_j)) if s > first_pressure_ns + 500_000_000]
    live_angle = np.array([live_j[s][0][0] for s in stamps])
    re_angle = np.array([re_j[s][0][0] for s in stamps])
    same_validity = np.isnan(live_angle) == np.isnan(re_angle)
    finite = np.isfinite(live_angle) & np.isfinite(re_angle)
    difference = np.abs(live_angle - re_angle)[finite]
    moved = np.ptp(re_angle[finite])
    print(f"\nlive graph reproduced: {len(common)} scans, lengths identical; {len(stamps)} estimates compared: "
          f"validity equal for {same_validity.mean():.1%}; |angle diff| median {np.median(difference):.2e} rad, "
          f"p95 {np.quantile(difference, 0.95):.2e} rad, max {difference.max():.2e} rad over a {moved:.3f} rad range")
    assert same_validity.mean() > 0.9  # the rest: a pressure sample received in another order than recorded
    assert finite.mean() > 0.5 and moved > 0.05  # the loop moved the joint
    assert np.median(difference) < 1e-9
    assert np.quantile(difference, 0.95) < 1e-3
