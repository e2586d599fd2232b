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
from softinduct_ros.estimation.halves import plate_pose
from softinduct_ros.estimation.lengths import LengthCalibration
from softinduct_ros.sim.bellows_joint import imu_rotation_vector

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


_BELLOWS_CHANNELS = ["L_1a", "L_2a", "L_3b", "L_4b"]
_MOCAP = ["x_mocap", "y_mocap", "z_mocap"]


def _bellows_halves(t: np.ndarray, seed: int) -> np.ndarray:
    """``(N, 4)`` true ``u_a, v_a, u_b, v_b``: the proximal half's share of the bend wanders 35-65 %."""
    u, v = 0.35 * np.sin(0.9 * t + seed), 0.35 * np.sin(1.3 * t + 2 * seed)
    share_u, share_v = 0.5 + 0.15 * np.sin(0.4 * t + seed), 0.5 + 0.15 * np.cos(0.7 * t + seed)
    return np.column_stack([u * (1 - share_u), v * (1 - share_v), u * share_u, v * share_v])


def _bellows_inductance(q: np.ndarray) -> np.ndarray:
    u_a, v_a, u_b, v_b = q.T
    return 4e-6 * np.column_stack([1 + 0.8 * v_a + 0.6 * u_a**2, 1 - 0.8 * u_a + 0.6 * v_a**2,
                                   1 - 0.8 * v_b + 0.6 * u_b**2, 1 + 0.8 * u_b + 0.6 * v_b**2])


def _bellows_bag(path: Path, seed: int, mocap: bool = True) -> Path:
    """Coils at 100 Hz read their own half (1e-10 H noise); IMU ``u, v`` (+ plate position) at 50 Hz."""
    rng = np.random.default_rng(seed)
    times = np.arange(1.0, 9.0, 1 / 100)
    q = _bellows_halves(times, seed)
    inductance = _bellows_inductance(q) + rng.normal(0, 1e-10, (times.size, 4))
    messages = [("/inductance", t, _inductance_msg(t, _BELLOWS_CHANNELS, x, [0] * 4)) for t, x in zip(times, inductance)]
    truth_t = times[::2] + 1e-3
    poses = plate_pose(_bellows_halves(truth_t, seed))
    imu = np.array([imu_rotation_vector(p[:3, :3]) for p in poses])
    names = ["u_imu", "v_imu", *_MOCAP] if mocap else ["u", "v"]
    truth = np.column_stack([imu, poses[:, :3, 3]]) if mocap else imu
    messages += [("/sim/ground_truth", t, _truth_msg(t, names, row)) for t, row in zip(truth_t, truth)]
    return write_bag(path, messages)


def _calibrate_bellows(tmp_path: Path, capsys: pytest.CaptureFixture[str], *options: str,
                       mocap: bool = True) -> tuple[dict[str, Any], BellowsCalibration]:
    out = tmp_path / "b.yaml"
    assert main(["calibrate", str(_bellows_bag(tmp_path / "bag", 0, mocap)), "--preset", "bellows-orientation",
                 "--verify", str(_bellows_bag(tmp_path / "v", 1, mocap)), "-o", str(out), "--json", *options]) == 0
    flat = read_ros_parameters(out, "joint_estimator")
    assert flat["mode"] == "bellows"
    return json.loads(capsys.readouterr().out), BellowsCalibration.from_parameters(flat)


@pytest.mark.parametrize("sensors", [1, 2])
def test_bellows_orientation_preset(tmp_path: Path, capsys: pytest.CaptureFixture[str], sensors: int) -> None:
    report, calibration = _calibrate_bellows(tmp_path, capsys, "--sensors", str(sensors))
    assert report["halves"] == "pose"
    assert len(calibration.models["v_a"].input_names) == sensors
    assert report["orientation_rmse_rad"] < (math.radians(0.1) if sensors == 2 else math.radians(5.0))


def _half_error_rad(calibration: BellowsCalibration, seed: int) -> float:
    """RMS error of the fitted per-half models against the true halves of a fresh sweep."""
    q = _bellows_halves(np.arange(1.0, 9.0, 1 / 100), seed)
    inductance = _bellows_inductance(q)
    channel = {name: inductance[:, i] for i, name in enumerate(_BELLOWS_CHANNELS)}
    estimated = np.column_stack([calibration.models[t].evaluate(np.column_stack([channel[n] for n in
                                 calibration.models[t].input_names])) for t in ("u_a", "v_a", "u_b", "v_b")])
    return float(np.sqrt(np.mean((estimated - q) ** 2)))


def test_pose_targets_learn_each_halfs_own_bend(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    report, calibration = _calibrate_bellows(tmp_path, capsys, "--halves", "pose")
    assert report["halves"] == "pose"
    assert _half_error_rad(calibration, 2) < math.radians(0.1)
    assert report["orientation_rmse_rad"] < math.radians(0.1)


def test_the_imu_split_mislearns_unevenly_bent_halves(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    report, calibration = _calibrate_bellows(tmp_path, capsys, "--halves", "imu-split")
    # u_a = u_b = u/2 is off by up to 15 % of the bend where the halves share it unevenly, and each
    # half's coils see their own half only: the halves and their composition are both wrong
    assert _half_error_rad(calibration, 2) > math.radians(1.0)
    assert report["orientation_rmse_rad"] > math.radians(1.0)


def test_the_imu_split_needs_no_motion_capture(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    report, calibration = _calibrate_bellows(tmp_path, capsys, "--halves", "imu-split", mocap=False)
    assert report["halves"] == "imu-split" and report["orientation_rmse_rad"] < math.radians(5.0)
    assert calibration.models["u_b"].n_samples > 300


def test_pose_targets_without_motion_capture_are_one_error_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = _bellows_bag(tmp_path / "bag", 0, mocap=False)
    assert main(["calibrate", str(bag), "--preset", "bellows-orientation", "-o", str(tmp_path / "x.yaml")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and err.count("\n") == 1
    assert "x_mocap" in err and "--halves imu-split" in err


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
