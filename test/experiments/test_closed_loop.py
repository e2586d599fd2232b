"""Closed-loop protocols in-process: the chain runs and tracks, and the seed's comparisons hold.

Shortened protocols (a few 4 s steps, 8 s for the slower continuum loop, after 3 s of settling) on the calibrations in
``config/experiments/``. Bounds: the seed's steady-state means are 1.73 deg (revolute, SD 0.69),
1.25 deg (continuum, SD 0.63) and 2.98 deg (bellows 0 kg, SD 1.46); a 2 s steady window after a
2 s transient is shorter than the seed's 5 s one, so the bounds allow the seed's mean plus about
two of its SDs.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from softinduct_ros.cli.simulate import default_params_file
from softinduct_ros.control.configuration import CONTROLLER_DEFAULTS, ControllerMode
from softinduct_ros.estimation.configuration import FORCE_TERMS
from softinduct_ros.estimation.fits import read_ros_parameters
from softinduct_ros.experiments.beds import FeedbackKind, bed_of
from softinduct_ros.experiments.calibrate_bed import BedCalibration, read_parameters
from softinduct_ros.experiments.closed_loop import (
    ExperimentConfig,
    ExperimentResult,
    error_budget,
    reference_for,
    run_experiment,
    sensing_config,
)
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.experiments.metrics import tracking_report
from softinduct_ros.sim.bellows_joint import SEED_COIL_PLAY_RAD
from softinduct_ros.sim.protocols import BedKind

REVOLUTE_SIM = default_params_file(BedKind.REVOLUTE).parents[1] / "revolute_sim.yaml"


@cache
def _calibration(kind: BedKind) -> BedCalibration:
    return read_parameters(default_params_file(kind), kind)


@cache
def _trial(mode: ControllerMode, feedback: FeedbackKind = FeedbackKind.ESTIMATE, steps: int = 2,
           step_duration_s: float = 4.0, coil_play_rad: float = 0.0) -> ExperimentResult:
    config = ExperimentConfig(mode, feedback, steps=steps, step_duration_s=step_duration_s, settle_s=3.0,
                              coil_play_rad=coil_play_rad)
    return run_experiment(config, _calibration(bed_of(mode)))


def _steady_deg(result: ExperimentResult) -> float:
    return math.degrees(result.report.steady_mean_rad)


def test_revolute_smart_braid_loop_tracks_the_steps() -> None:
    result = _trial(ControllerMode.REVOLUTE_PID)
    assert len(result.report.steps) == 2
    assert _steady_deg(result) < 1.73 + 2 * 0.69
    assert result.extras["max_valve_pressure_pa"] <= 0.31e6


def test_encoder_feedback_tracks_at_least_as_well_as_the_smart_braids() -> None:
    encoder = _steady_deg(_trial(ControllerMode.REVOLUTE_PID, FeedbackKind.GROUND_TRUTH))
    assert encoder <= _steady_deg(_trial(ControllerMode.REVOLUTE_PID))


@pytest.mark.slow
def test_joint_controller_holds_the_preload_where_independent_pids_drift() -> None:
    pid, joint = _trial(ControllerMode.REVOLUTE_PID, steps=3), _trial(ControllerMode.REVOLUTE_JOINT, steps=3)
    assert joint.extras["steady_preload_abs_error_n"] < 2.0
    assert pid.extras["steady_preload_abs_error_n"] > 2.0 * joint.extras["steady_preload_abs_error_n"]
    assert _steady_deg(joint) < 1.73 + 2 * 0.69


def test_continuum_feedback_beats_feedforward() -> None:
    feedback = _steady_deg(_trial(ControllerMode.CONTINUUM_RATE, step_duration_s=8.0))
    assert feedback < 1.25 + 2 * 0.63
    assert _steady_deg(_trial(ControllerMode.CONTINUUM_FEEDFORWARD, step_duration_s=8.0)) > 2.0 * feedback


def test_continuum_steady_error_is_the_loops_not_the_eq_5_11_estimates() -> None:
    """Error budget: Eq 5.11 is verified to 0.023 deg (continuum.yaml); the residual is the rate loop's."""
    result = _trial(ControllerMode.CONTINUUM_RATE, step_duration_s=8.0)
    estimation = math.degrees(result.extras["steady_estimation_rms_rad"])
    control = math.degrees(result.extras["steady_control_rms_rad"])
    assert estimation < 0.1
    assert control > 5.0 * estimation
    assert _steady_deg(result) <= estimation + control + 1e-9  # reference - truth = control + estimation errors


def test_error_budget_splits_reference_minus_truth_into_estimation_and_control() -> None:
    time_s = np.arange(0.0, 8.0, 0.004)
    reference = np.where(time_s < 4.0, 0.2, -0.1)[:, None]
    truth = reference - 0.03 + 0.01 * np.sin(40.0 * time_s)[:, None]  # +-0.01 rad ripple about a 0.03 rad lag
    estimate = reference - 0.02
    report = tracking_report(time_s, reference, time_s, truth)
    budget = error_budget(report, time_s, reference, truth, estimate)
    assert budget["steady_control_rms_rad"] == pytest.approx(0.02)
    assert budget["steady_estimation_rms_rad"] == pytest.approx(math.sqrt(0.01**2 + 0.01**2 / 2), rel=0.02)
    assert report.steady_mean_rad <= sum(budget.values())


def test_bellows_loop_tracks_the_orientation_steps() -> None:
    result = _trial(ControllerMode.BELLOWS_RATE)
    assert _steady_deg(result) < 2.98 + 2 * 1.46
    assert result.extras["max_valve_pressure_pa"] <= 0.41e6


@pytest.mark.parametrize("coil_play_rad", [0.0, SEED_COIL_PLAY_RAD], ids=["ideal_coils", "seed_coil_error"])
def test_imu_feedback_is_better_only_when_the_coils_carry_the_seeds_calibration_error(coil_play_rad: float) -> None:
    """Table 6.5's comparison on three of its 10 s steps at 0 kg (default calibration, fitted without play).

    With ideal coils the estimate is as good as the IMU; with the play that reproduces Table 6.3's
    1.11 deg the IMU loop is ahead, and the inductance loop stays within the seed's 2.98 deg.
    """
    estimate, imu = (_trial(ControllerMode.BELLOWS_RATE, feedback, steps=3, step_duration_s=10.0,
                            coil_play_rad=coil_play_rad) for feedback in (FeedbackKind.ESTIMATE, FeedbackKind.GROUND_TRUTH))
    gap_deg = _steady_deg(estimate) - _steady_deg(imu)
    if coil_play_rad:
        assert 0.3 < gap_deg and _steady_deg(estimate) < 2.98
    else:
        assert abs(gap_deg) < 0.05


@pytest.mark.parametrize("kind", list(BedKind))
def test_reference_is_named_after_the_measured_truth_and_truncated(kind: BedKind) -> None:
    mode = {BedKind.REVOLUTE: ControllerMode.REVOLUTE_PID, BedKind.CONTINUUM: ControllerMode.CONTINUUM_RATE,
            BedKind.BELLOWS: ControllerMode.BELLOWS_RATE}[kind]
    reference = reference_for(ExperimentConfig(mode, steps=25, step_duration_s=2.0))
    assert len(reference.values) == 25 and reference.total_duration_s == pytest.approx(50.0)
    assert reference.names == (("u_imu", "v_imu") if kind is BedKind.BELLOWS else ("alpha",))
    assert np.all(np.abs(np.degrees(reference.values)) <= 60.0 + 1e-9)


def test_the_default_protocol_is_the_seeds() -> None:
    assert len(reference_for(ExperimentConfig(ControllerMode.REVOLUTE_PID)).values) == 21
    bellows_9kg = reference_for(ExperimentConfig(ControllerMode.BELLOWS_RATE, end_mass_kg=9.0))
    assert len(bellows_9kg.values) == 10 and np.max(np.degrees(bellows_9kg.values)) == pytest.approx(25.0)


@pytest.mark.parametrize(("change", "match"), [
    ({"steps": 0}, "steps = 0"), ({"end_mass_kg": 12.0}, "end_mass_kg"), ({"step_duration_s": 0.001}, "step_duration_s"),
    ({"load_torque_n_m": math.nan}, "load_torque_n_m"), ({"vented_s": -1.0}, "vented_s = -1.0 must be in"),
    ({"control_period_s": -0.004}, "control_period_s = -0.004 must be in"),
    ({"coil_play_rad": -0.01}, r"coil_play_rad = -0.01 must be in \[0, 0.2\] rad"),
    ({"coil_play_rad": 0.01}, "coil_play_rad applies to the bellows bed, not revolute"),
])
def test_invalid_trial_options_are_refused(change: dict[str, float], match: str) -> None:
    with pytest.raises(ExperimentConfigError, match=match):
        ExperimentConfig(ControllerMode.REVOLUTE_PID, **change)  # type: ignore[arg-type]


def test_a_calibration_of_another_bed_is_refused() -> None:
    with pytest.raises(ExperimentConfigError, match="continuum calibration cannot run"):
        run_experiment(ExperimentConfig(ControllerMode.REVOLUTE_PID, steps=1), _calibration(BedKind.CONTINUUM))


def _from_vented(estimator: dict, controller: dict | None = None) -> ExperimentResult:
    """One step after 3 s with vented muscles (the graph's plant runs before the controller starts)."""
    config = ExperimentConfig(ControllerMode.REVOLUTE_PID, steps=1, step_duration_s=4.0, settle_s=3.0, vented_s=3.0,
                              estimator_parameters=estimator, controller_parameters=controller or {})
    return run_experiment(config, _calibration(BedKind.REVOLUTE))


def test_the_loop_starts_from_vented_muscles_with_revolute_sims_redundancy_check() -> None:
    estimator = read_ros_parameters(REVOLUTE_SIM, "joint_estimator")
    assert estimator["fault_detection"] is True
    result = _from_vented(estimator)
    assert result.extras["max_valve_pressure_pa"] > 0.1e6
    assert _steady_deg(result) < 1.73 + 2 * 0.69


def test_without_the_pressure_gate_slack_cables_stall_a_loop_that_holds_for_good() -> None:
    estimator = read_ros_parameters(REVOLUTE_SIM, "joint_estimator") | {"fault_min_pressure_pa": 0.0}
    result = _from_vented(estimator, {"invalid_hold_limit_s": 1e9})
    assert result.extras["max_valve_pressure_pa"] == 0.0  # both muscles flagged: the controller holds 0 Pa
    assert _steady_deg(result) > 10.0


def test_without_the_pressure_gate_the_hold_limit_restarts_the_loop_with_the_preload() -> None:
    # after invalid_hold_limit_s (1 s) of flagged estimates the controller sends the neutral
    # command (the preload at the neutral lengths), the cables tighten, the estimates recover
    estimator = read_ros_parameters(REVOLUTE_SIM, "joint_estimator") | {"fault_min_pressure_pa": 0.0}
    result = _from_vented(estimator)
    assert result.extras["max_valve_pressure_pa"] > 0.1e6
    assert _steady_deg(result) < 1.73 + 2 * 0.69


def test_the_calibration_file_feeds_both_nodes_the_same_fitted_muscles() -> None:
    estimator = read_ros_parameters(default_params_file(BedKind.REVOLUTE), "joint_estimator")
    controller = read_ros_parameters(default_params_file(BedKind.REVOLUTE), "controller")
    for name in [f"force_{term}" for term in FORCE_TERMS]:
        assert controller[name] == estimator[name] != CONTROLLER_DEFAULTS[name]  # fitted, not Table 5.2
    assert controller["extended_length_m"] == estimator["extended_length_m"]
    assert controller["revolute.neutral_length_m"] == estimator["neutral_length_m"]
    assert controller["revolute.compliance_m_per_n"] == estimator["compliance_m_per_n"]


def test_an_unknown_estimator_parameter_is_refused() -> None:
    with pytest.raises(ExperimentConfigError, match="not joint_estimator parameters"):
        run_experiment(ExperimentConfig(ControllerMode.REVOLUTE_PID, steps=1, estimator_parameters={"fault_treshold": 1.0}),
                       _calibration(BedKind.REVOLUTE))


def test_the_sensing_rate_can_match_a_graph_deployment() -> None:
    seed = sensing_config(ExperimentConfig(ControllerMode.REVOLUTE_PID))
    graph = sensing_config(ExperimentConfig(ControllerMode.REVOLUTE_PID, sensing_rate_hz=500.0))
    assert seed.sensing_rate_hz == 1000.0 and graph.sensing_rate_hz == 500.0  # §5.2.4: 1 kHz
    assert graph.tank_capacitance_f == seed.tank_capacitance_f


@pytest.mark.slow
def test_continuum_meets_the_seeds_figure_on_the_seeds_protocol() -> None:
    """Issue criterion on the full §5.3 protocol (21 steps of 10 s, 5 s steady windows): Smart Braid
    feedback <= 1.25 deg steady-state RMS (seed: 1.25 deg); feed-forward several times worse
    (seed: 14.98 deg)."""
    calibration = _calibration(BedKind.CONTINUUM)
    feedback = _steady_deg(run_experiment(ExperimentConfig(ControllerMode.CONTINUUM_RATE), calibration))
    feedforward = _steady_deg(run_experiment(ExperimentConfig(ControllerMode.CONTINUUM_FEEDFORWARD), calibration))
    assert feedback <= 1.25
    assert feedforward > 3.0 * feedback
