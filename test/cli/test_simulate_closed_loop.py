"""``softinduct simulate`` closed loop: JSON keys, bag -> ``softinduct report`` parity, errors, calibration."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from softinduct_ros.bags import BagReader
from softinduct_ros.cli.main import main
from softinduct_ros.experiments.calibrate_bed import read_parameters
from softinduct_ros.experiments.loop_bag import LOOP_TOPICS
from softinduct_ros.sim.protocols import BedKind
from softinduct_ros.sim.recording import RECORDED_TOPICS

_SHORT = ["--steps", "2", "--step-duration", "1", "--json"]


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    assert main(["simulate", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_closed_loop_prints_the_seeds_metrics(capsys: pytest.CaptureFixture[str]) -> None:
    summary = _run(capsys, "continuum", *_SHORT)
    assert summary["controller"] == "continuum_rate" and summary["feedback"] == "estimate"
    assert summary["steps"] == 2 and len(summary["per_step"]) == 2
    assert 0.0 < summary["steady_state_rms_deg"] < summary["transient_rms_deg"]
    assert 0.05e6 <= summary["max_valve_pressure_pa"] <= 0.20e6


def test_a_recorded_run_reports_the_same_numbers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "loop"
    summary = _run(capsys, "revolute", *_SHORT, "--record", str(bag))
    with BagReader(bag) as reader:
        assert set(reader.topics) == set(RECORDED_TOPICS) | set(LOOP_TOPICS)
    assert main(["report", str(bag), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    for key in ("steady_state_rms_deg", "transient_rms_deg", "max_valve_pressure_pa", "preload_mean_n"):
        assert report[key] == pytest.approx(summary[key], abs=1e-6)
    assert report["steps"] == summary["steps"] == 2


@pytest.mark.parametrize(("argv", "match"), [
    (["revolute", "--mass", "9"], "--mass applies to the bellows"),
    (["bellows", "--load-torque", "0.65"], "--load-torque applies to the revolute"),
    (["continuum", "--controller", "revolute_pid"], "cannot run the revolute controller"),
    (["revolute", "--steps", "0"], "steps = 0"),
    (["revolute", "--protocol", "calibration", "--steps", "2"],
     "--protocol run a scripted valve sequence and --steps the closed loop"),
    (["bellows", "--duration", "1", "--mass", "9"], "--duration run a scripted valve sequence and --mass"),
    (["revolute", "--coil-play-rad", "0.01"], "--coil-play-rad applies to the bellows bed, not revolute"),
    (["continuum", "--calibrate-to", "x.yaml", "--coil-play-rad", "0.01"], "--coil-play-rad applies to the bellows"),
    (["bellows", "--coil-play-rad", "-0.01"], "--coil-play-rad -0.01 must be in [0, 0.2] rad"),
])
def test_invalid_closed_loop_options_are_refused(argv: list[str], match: str,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", *argv]) == 1
    assert match in capsys.readouterr().err


def test_a_missing_params_file_names_the_fix(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "revolute", "--params", str(tmp_path / "none.yaml")]) == 1
    assert "--calibrate-to" in capsys.readouterr().err


def test_calibrate_to_writes_a_loadable_params_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "continuum.yaml"
    summary = _run(capsys, "continuum", "--calibrate-to", str(path), "--duration", "30", "--json")
    calibration = read_parameters(path, BedKind.CONTINUUM)
    assert calibration.continuum_model is not None and calibration.feedforward is not None
    assert summary["fit_eq_5_11_r_squared"] > 0.99
    assert summary["verification_angle_rms_rad"] < 0.02


@pytest.mark.slow
def test_without_options_the_revolute_bed_runs_the_seeds_protocol_and_meets_its_figure(
        capsys: pytest.CaptureFixture[str]) -> None:
    # the seed's defaults: Smart Braid feedback, the Table 5.3 PIDs, 21 pseudo-random 10 s steps
    summary = _run(capsys, "revolute", "--json")
    assert (summary["controller"], summary["feedback"], summary["steps"]) == ("revolute_pid", "estimate", 21)
    assert summary["steady_state_rms_deg"] <= 1.73  # the seed's steady-state RMS (Table 5.3 loop)
    assert summary["max_valve_pressure_pa"] <= 0.31e6
