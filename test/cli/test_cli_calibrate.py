"""``softinduct calibrate`` on synthetic bags written with the project's bag writer."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.cli.main import main
from softinduct_ros.estimation.bellows import BellowsCalibration
from softinduct_ros.estimation.fits import read_ros_parameters
from softinduct_ros.estimation.lengths import LengthCalibration

TYPES = {"/inductance": "softinduct_msgs/msg/InductanceArray",
         "/sim/actuator_lengths": "softinduct_msgs/msg/ActuatorLengthArray",
         "/sim/ground_truth": "sensor_msgs/msg/JointState"}
SLOPE_M_PER_H = (-14.68e3, -13.9e3)
OFFSET_M = (0.333628, 0.330)


def _header(t: float) -> Any:
    types = default_typestore().types
    stamp = types["builtin_interfaces/msg/Time"](sec=int(t), nanosec=round((t % 1) * 1e9))
    return types["std_msgs/msg/Header"](stamp=stamp, frame_id="")


def _inductance_msg(t: float, names: list[str], values: np.ndarray, flags: list[int]) -> Any:
    return default_typestore().types[TYPES["/inductance"]](
        header=_header(t), channel_names=names, data_codes=np.ones(len(names), np.uint32),
        frequency_hz=np.full(len(names), 3e6), inductance_h=np.asarray(values, float),
        error_flags=np.asarray(flags, np.uint8), sequence=0)


def _lengths_msg(t: float, names: list[str], values: np.ndarray) -> Any:
    return default_typestore().types[TYPES["/sim/actuator_lengths"]](
        header=_header(t), names=names, length_m=np.asarray(values, float),
        velocity_m_per_s=np.zeros(len(names)), valid=np.ones(len(names), bool))


def _truth_msg(t: float, names: list[str], values: np.ndarray) -> Any:
    return default_typestore().types[TYPES["/sim/ground_truth"]](
        header=_header(t), name=names, position=np.asarray(values, float), velocity=np.zeros(len(names)),
        effort=np.zeros(len(names)))


def write_bag(path: Path, messages: list[tuple[str, float, Any]]) -> Path:
    store = default_typestore()
    with BagWriter(path) as writer:
        for topic in {m[0] for m in messages}:
            writer.add_topic(topic, TYPES[topic])
        for topic, t, msg in sorted(messages, key=lambda m: m[1]):
            writer.write(topic, bytes(store.serialize_cdr(msg, TYPES[topic])), int(t * 1e9))
    return path


def muscle_bag(path: Path, seed: int = 0, duration_s: float = 10.0) -> Path:
    """Two muscles swept by triangle waves; inductance at 100 Hz (+0.24 nH noise), truth at 75 Hz."""
    rng = np.random.default_rng(seed)
    names = ["muscle_1", "muscle_2"]

    def length(t: float) -> np.ndarray:
        phase = np.array([t / 5.0, t / 3.5 + 0.3]) % 1.0
        return 0.2325 + 0.0575 * (1 - np.abs(2 * phase - 1))

    messages = []
    for t in np.arange(1.0, 1.0 + duration_s, 1 / 100):
        lengths = length(t)
        inductance = (lengths - np.array(OFFSET_M)) / np.array(SLOPE_M_PER_H) + rng.normal(0, 0.24e-9, 2)
        messages.append(("/inductance", t, _inductance_msg(t, names, inductance, [0, 0])))
    for t in np.arange(1.0, 1.0 + duration_s, 1 / 75):
        messages.append(("/sim/actuator_lengths", t, _lengths_msg(t, names, length(t))))
    return write_bag(path, messages)


def test_muscle_length_preset_recovers_the_lines(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = muscle_bag(tmp_path / "bag")
    out = tmp_path / "cal.yaml"
    assert main(["calibrate", str(bag), "--preset", "muscle-length", "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["r2"] >= 0.999 and report["residual_rms"] <= 0.5e-3 and report["verification_rms"] <= 0.5e-3
    assert report["units"] == "m"
    cal = LengthCalibration.from_parameters(read_ros_parameters(out, "calibration"))
    np.testing.assert_allclose(cal.slope_m_per_h, SLOPE_M_PER_H, rtol=0.01)
    assert cal.channel_names == ("muscle_1", "muscle_2")


def test_verify_bag_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag, other = muscle_bag(tmp_path / "a", 1, 12.0), muscle_bag(tmp_path / "b", 2, 12.0)
    plot = tmp_path / "fit.png"
    assert main(["calibrate", str(bag), "--preset", "muscle-length", "--verify", str(other), "-o",
                 str(tmp_path / "c.yaml"), "--plot", str(plot)]) == 0
    assert "verification RMS" in capsys.readouterr().out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_explicit_model_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = muscle_bag(tmp_path / "bag", duration_s=8.0)
    out = tmp_path / "m.yaml"
    assert main(["calibrate", str(bag), "--model", "linear", "--input", "/inductance:inductance_h[1]",
                 "--target", "/sim/actuator_lengths:length_m[muscle_2]", "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["models"][0]["inputs"] == ["1"]
    assert read_ros_parameters(out, "calibration")["model.coefficients"][0] == pytest.approx(SLOPE_M_PER_H[1], rel=0.01)


def _bellows_bag(path: Path, seed: int) -> Path:
    rng = np.random.default_rng(seed)
    names = ["L_1a", "L_2a", "L_3b", "L_4b"]
    messages = []
    for k, t in enumerate(np.arange(1.0, 9.0, 1 / 100)):
        u, v = 0.35 * math.sin(0.9 * t + seed), 0.35 * math.sin(1.3 * t + 2 * seed)
        half_u, half_v = u / 2, v / 2
        inductance = 4e-6 * np.array([1 + 0.8 * half_v + 0.6 * half_u**2, 1 - 0.8 * half_u + 0.6 * half_v**2,
                                      1 - 0.8 * half_v + 0.6 * half_u**2, 1 + 0.8 * half_u + 0.6 * half_v**2])
        messages.append(("/inductance", t, _inductance_msg(t, names, inductance + rng.normal(0, 1e-10, 4), [0] * 4)))
        if k % 2 == 0:
            messages.append(("/sim/ground_truth", t + 1e-3, _truth_msg(t + 1e-3, ["u", "v"], np.array([u, v]))))
    return write_bag(path, messages)


@pytest.mark.parametrize("sensors", [1, 2])
def test_bellows_orientation_preset(tmp_path: Path, capsys: pytest.CaptureFixture[str], sensors: int) -> None:
    bag = _bellows_bag(tmp_path / "bag", 0)
    out = tmp_path / "b.yaml"
    assert main(["calibrate", str(bag), "--preset", "bellows-orientation", "--sensors", str(sensors),
                 "--verify", str(_bellows_bag(tmp_path / "v", 1)), "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    flat = read_ros_parameters(out, "joint_estimator")
    assert flat["mode"] == "bellows"
    assert len(BellowsCalibration.from_parameters(flat).models["v_a"].input_names) == sensors
    assert report["orientation_rmse_rad"] < (math.radians(0.1) if sensors == 2 else math.radians(5.0))


def test_missing_bag_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["calibrate", str(tmp_path / "nope"), "--preset", "muscle-length", "-o", str(tmp_path / "x.yaml")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and err.count("\n") == 1


def test_corrupt_bag_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "bad"
    bag.mkdir()
    (bag / "bad_0.mcap").write_bytes(b"\x89MCAP0\r\n garbage")
    assert main(["calibrate", str(bag), "--preset", "muscle-length", "-o", str(tmp_path / "x.yaml")]) == 1
    assert capsys.readouterr().err.startswith("ERROR: ")


def test_unknown_selector_is_reported(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = muscle_bag(tmp_path / "bag", duration_s=4.0)
    assert main(["calibrate", str(bag), "--model", "linear", "--input", "/inductance:inductance_h[muscle_9]",
                 "--target", "/sim/actuator_lengths:length_m[muscle_1]", "-o", str(tmp_path / "x.yaml")]) == 1
    assert "muscle_9" in capsys.readouterr().err
