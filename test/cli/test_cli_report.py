"""``softinduct report``: seed metrics from a bag with a step reference and a ground truth."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from softinduct_ros.bags import BagReader, BagWriter
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.cli.main import main
from softinduct_ros.experiments.report import report_from_bag

STEP_S = 2.0
LEVELS_RAD = (0.2, -0.3, 0.1)


def _joint_state(store, t_s: float, names: list[str], positions: list[float]):
    time = store.types["builtin_interfaces/msg/Time"](sec=int(t_s), nanosec=round((t_s % 1) * 1e9))
    header = store.types["std_msgs/msg/Header"](stamp=time, frame_id="")
    return store.types["sensor_msgs/msg/JointState"](
        header=header, name=names, position=np.array(positions, float), velocity=np.array([], float),
        effort=np.array([], float))


def _write_experiment(bag: Path, steady_error_rad: float) -> None:
    store = default_typestore()
    with BagWriter(bag) as writer:
        writer.add_topic("/joint_reference", "sensor_msgs/msg/JointState")
        writer.add_topic("/sim/ground_truth", "sensor_msgs/msg/JointState")
        for k, t in enumerate(np.arange(0.0, STEP_S * len(LEVELS_RAD), 0.01)):
            level = LEVELS_RAD[min(int(t // STEP_S), len(LEVELS_RAD) - 1)]
            stamp_ns = round((100.0 + t) * 1e9)
            in_steady = (t % STEP_S) >= STEP_S / 2
            truth = level + (steady_error_rad if in_steady else 0.05)
            for topic, names, value in (("/joint_reference", ["alpha"], level),
                                        ("/sim/ground_truth", ["alpha", "cable_tension_1"], truth)):
                message = _joint_state(store, 100.0 + t, names, [value, 10.0][: len(names)])
                writer.write(topic, bytes(store.serialize_cdr(message, "sensor_msgs/msg/JointState")),
                             stamp_ns + k)


def test_report_prints_the_seed_metrics_as_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "run"
    _write_experiment(bag, steady_error_rad=math.radians(1.5))
    assert main(["report", str(bag), "--json", "--plot", str(tmp_path / "run.png")]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["steps"] == 3
    assert result["steady_state_rms_deg"] == pytest.approx(1.5, rel=1e-6)
    assert result["transient_rms_deg"] == pytest.approx(math.degrees(0.05), rel=1e-6)
    assert math.isnan(result["max_valve_pressure_pa"])
    assert (tmp_path / "run.png").stat().st_size > 1000


def test_report_names_a_missing_truth_joint(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "run"
    _write_experiment(bag, steady_error_rad=0.0)
    assert main(["report", str(bag), "--truth", "theta"]) == 1
    assert "has no joint(s) ['theta']" in capsys.readouterr().err


def test_report_of_a_non_bag_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file")
    assert main(["report", str(tmp_path / "junk.mcap")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR:") and len(err.strip().splitlines()) == 1


def test_the_recorded_estimate_is_read_for_the_plot_invalid_as_nan(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    _write_experiment(bag, steady_error_rad=0.0)
    store = default_typestore()
    estimate_type = "softinduct_msgs/msg/JointEstimate"
    with BagWriter(bag.with_name("with_estimate")) as writer:
        for topic, msgtype in (("/joint_reference", "sensor_msgs/msg/JointState"),
                               ("/sim/ground_truth", "sensor_msgs/msg/JointState"), ("/joint_estimate", estimate_type)):
            writer.add_topic(topic, msgtype)
        with BagReader(bag) as reader:
            for message in reader.messages():
                writer.write(message.topic, message.data, message.log_time_ns)
        for k, (position, valid) in enumerate(((0.2, True), (0.25, False), (0.3, True))):
            time = store.types["builtin_interfaces/msg/Time"](sec=101, nanosec=k * 1000)
            msg = store.types[estimate_type](
                header=store.types["std_msgs/msg/Header"](stamp=time, frame_id=""), mode="revolute",
                joint_names=["alpha"], position=np.array([position]), velocity=np.array([0.0]),
                valid=np.array([valid]), actuator_names=[], actuator_position=np.array([], float),
                actuator_force_n=np.array([], float), connection_stretch_m=np.array([], float),
                actuator_healthy=np.array([], bool), u_a=0.0, v_a=0.0, u_b=0.0, v_b=0.0,
                lateral_offset_x_m=0.0, lateral_offset_y_m=0.0, status_message="")
            writer.write("/joint_estimate", bytes(store.serialize_cdr(msg, estimate_type)), round(101e9) + k)
    _, extras = report_from_bag(bag.with_name("with_estimate"))
    times, positions = extras["estimate_series"]
    np.testing.assert_allclose(times, [101.0, 101.000001, 101.000002])
    np.testing.assert_array_equal(positions[:, 0], [0.2, np.nan, 0.3])
    assert report_from_bag(bag)[1]["estimate_series"] is None
