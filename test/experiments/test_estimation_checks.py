"""Issue 6's estimation results on the plant simulators (experiments.estimation_checks).

Short protocols to keep the file fast (statistics noted per test); the full-protocol figures are
in the issue report. The calibrations are fitted from simulated sweeps, never from the plant model.
"""

from __future__ import annotations

import math

import pytest

from softinduct_ros.estimation.halves import HalfTargets
from softinduct_ros.experiments.calibrate_bed import BedCalibration, SweepData, collect_schedule, collect_sweep
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.experiments.estimation_checks import (
    SEED_GRID_LEVELS_PA,
    FaultCheck,
    LateralCheck,
    bellows_orientation_check,
    calibrate_revolute,
    fault_check,
    fit_bellows,
    lateral_check,
    length_fit_check,
    load_torque_check,
    loaded_length_check,
    pressure_grid_schedule,
    time_scaled,
)
from softinduct_ros.models.mckibben import ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION, PULLEY_RADIUS_M
from softinduct_ros.sim.protocols import LATERAL_TRIAL_S, BedKind, ProtocolKind, schedule_for
from softinduct_ros.sim.revolute import SEED_LOAD_TORQUE_N_M
from softinduct_ros.sim.runner import build_bed

#: The §5.2.2 grid (0.1-0.31 MPa in 0.035 MPa steps, 49 pairs) held 1.5 s instead of 30 s: 3600
#: samples at 50 Hz; the first hold starts from vented muscles and is left out of Eq 5.2.
_GRID_HOLD_S = 1.5


@pytest.fixture(scope="module")
def revolute() -> tuple[BedCalibration, SweepData]:
    return calibrate_revolute(pressure_grid_schedule(SEED_GRID_LEVELS_PA, _GRID_HOLD_S), length_start_s=_GRID_HOLD_S)


def test_the_length_calibration_meets_the_seeds_fit_over_the_seeds_stroke(
        revolute: tuple[BedCalibration, SweepData]) -> None:
    calibration, data = revolute
    assert calibration.lengths is not None
    check = length_fit_check(calibration.lengths, data)
    assert min(check.r_squared) >= 0.999 and max(check.residual_rms_m) <= 0.5e-3
    # §4.2.2: the seed calibrated 290 -> 232.5 mm (57 mm); the grid covers about the same
    assert all(50e-3 <= stroke <= 60e-3 for stroke in check.stroke_m)


def test_a_5_kg_load_leaves_the_mean_length_error_within_the_seeds(revolute: tuple[BedCalibration, SweepData]) -> None:
    calibration, _ = revolute
    # 3 x 3 upper grid levels (0.17-0.31 MPa), 3 s holds: 27 s, ~1350 samples
    levels = pressure_grid_schedule(SEED_GRID_LEVELS_PA[2::2], 3.0)
    check = loaded_length_check(calibration, 5.0, levels)
    assert abs(check.mean_error_m) <= 1.1e-3  # §4.3: -1.05 mm at 5 kg
    # the joint side sees the connection stretch (49 N on 0.0547 mm/N) unless Eq 5.3 removes it
    assert check.joint_mean_error_m > 1.1e-3 and abs(check.compensated_joint_mean_error_m) <= 1.1e-3


@pytest.mark.parametrize(("torque_n_m", "loaded", "seed_error_deg"),
                         [(SEED_LOAD_TORQUE_N_M, 1, 6.0), (-SEED_LOAD_TORQUE_N_M, 0, 3.0)])
def test_compliance_compensation_keeps_the_angle_within_2_deg_under_load(
        revolute: tuple[BedCalibration, SweepData], torque_n_m: float, loaded: int, seed_error_deg: float) -> None:
    calibration, _ = revolute
    check = load_torque_check(calibration, torque_n_m, n_steps=4, hold_s=4.0)  # 4 steps: 8 s steady, 400 samples
    assert check.compensated_rms_rad <= math.radians(2.0)
    # uncompensated, the loaded tendon's estimate is off by at least the seed's 3 / 6 deg
    # (its stretch from the load alone, tau/r on Table 5.1's compliance: 3.2 / 6.4 deg)
    compliance = (ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION)[loaded].compliance_m_per_n
    load_only_deg = math.degrees(abs(torque_n_m) / PULLEY_RADIUS_M * compliance / PULLEY_RADIUS_M)
    assert load_only_deg == pytest.approx(seed_error_deg, abs=0.5)
    assert abs(check.actuator_uncompensated_mean_rad[loaded]) >= math.radians(seed_error_deg)


@pytest.fixture(scope="module")
def fault(revolute: tuple[BedCalibration, SweepData]) -> FaultCheck:
    return fault_check(revolute[0], n_steps=4, hold_s=4.0)  # 0.3 uH on muscle 1 from 7 s; 5 ms samples


def test_a_biased_coil_is_flagged_within_half_a_second(fault: FaultCheck) -> None:
    assert fault.detection_delay_s <= 0.5 and not fault.other_flagged
    assert fault.unprotected_rms_rad > 5.0 * fault.faulty_rms_rad  # without detection the bias goes through


def test_the_remaining_sensor_keeps_within_twice_its_own_healthy_error(fault: FaultCheck) -> None:
    assert fault.faulty_rms_rad <= 2.0 * fault.remaining_healthy_rms_rad


def test_the_estimate_after_a_fault_stays_within_twice_the_healthy_fused_error(fault: FaultCheck) -> None:
    # 1.3x with the seed's c = 0 braid (sim/muscle.py); 2.1x, an xfail, with the woven braid's
    # larger Eq 5.2 stretch residual (0.6 mm against 0.3 mm in config/experiments/revolute.yaml's fit)
    assert fault.faulty_rms_rad <= 2.0 * fault.healthy_rms_rad


def test_a_grid_without_a_positive_hold_is_refused() -> None:
    with pytest.raises(ExperimentConfigError, match="hold_s"):
        pressure_grid_schedule(SEED_GRID_LEVELS_PA, 0.0)


#: The bellows protocols at 1/30 of the seed's time (11 min per mass -> 22 s; 47/61 s periods -> 1.6/2 s):
#: 5500 calibration and 1500 verification samples at 50 Hz.
_BELLOWS_TIME_SCALE = 1.0 / 30.0


def _short_bellows(protocol: ProtocolKind, seed: int) -> SweepData:
    bed = build_bed(BedKind.BELLOWS, seed)
    schedule = time_scaled(schedule_for(BedKind.BELLOWS, protocol, bed.max_pressure_pa), _BELLOWS_TIME_SCALE)
    return collect_schedule(BedKind.BELLOWS, bed, schedule, seed)


@pytest.fixture(scope="module")
def bellows_sweeps() -> tuple[SweepData, SweepData]:
    return _short_bellows(ProtocolKind.CALIBRATION, 0), _short_bellows(ProtocolKind.VERIFICATION, 1)


@pytest.mark.parametrize("halves", list(HalfTargets))
@pytest.mark.parametrize(("sensors", "seed_rmse_deg"), [(2, 1.11), (1, 1.76)])
def test_the_bellows_verification_orientation_error_is_within_table_6_3(
        bellows_sweeps: tuple[SweepData, SweepData], sensors: int, seed_rmse_deg: float, halves: HalfTargets) -> None:
    check = bellows_orientation_check(*bellows_sweeps, sensors=sensors, halves=halves)
    assert check.rmse_rad <= math.radians(seed_rmse_deg) and check.invalid_fraction < 0.1


def test_the_bellows_calibration_never_reads_the_true_half_angles(bellows_sweeps: tuple[SweepData, SweepData]) -> None:
    data = bellows_sweeps[0]
    hidden = data.truth.copy()
    hidden[:, [data.truth_names.index(n) for n in ("u_a", "v_a", "u_b", "v_b")]] = math.nan
    blind = fit_bellows(data._replace(truth=hidden), 2)
    assert blind.models["u_b"].coefficients == fit_bellows(data, 2).models["u_b"].coefficients


@pytest.fixture(scope="module")
def lateral_sweep() -> SweepData:
    # one §6.4.2 trial up to its levelled, displaced condition (50 s)
    return collect_sweep(BedKind.BELLOWS, ProtocolKind.LATERAL, duration_s=LATERAL_TRIAL_S - 20.0)


@pytest.fixture(scope="module")
def lateral(bellows_sweeps: tuple[SweepData, SweepData], lateral_sweep: SweepData) -> LateralCheck:
    return lateral_check(fit_bellows(bellows_sweeps[0], 2), lateral_sweep)  # pose-derived targets (the default)


def test_the_lateral_protocol_displaces_the_level_plate_by_the_seeds_14_mm(lateral: LateralCheck) -> None:
    assert lateral.true_offset_m[0] == pytest.approx(14e-3, abs=1.5e-3)


def test_an_orientation_only_estimate_misses_the_lateral_offset(lateral: LateralCheck) -> None:
    assert all(abs(e) > 10e-3 for e in lateral.imu_error_m)  # §6.4.2: the IMU's -14.1 mm
    assert all(abs(e) > 10e-3 for e in lateral.orientation_only_error_m)


def test_the_split_joint_estimate_sees_the_lateral_offset_within_the_seeds_error(lateral: LateralCheck) -> None:
    assert all(abs(e) <= 1.3e-3 for e in lateral.split_joint_error_m)  # §6.4.2: -1.27 mm


def test_the_seeds_imu_split_targets_still_see_most_of_the_lateral_offset(
        bellows_sweeps: tuple[SweepData, SweepData], lateral_sweep: SweepData) -> None:
    # these short sweeps bend the halves less and more evenly (rms 9-10 deg, b/a 0.99-1.04) than the
    # full protocols (rms 20-22 deg, b/a 0.90), where the IMU split's bias leaves 2.1 mm (issue 6
    # report): only a quarter of the offset is asserted here
    check = lateral_check(fit_bellows(bellows_sweeps[0], 2, HalfTargets.IMU_SPLIT), lateral_sweep)
    assert all(abs(s) < 0.25 * abs(o) for s, o in zip(check.split_joint_error_m, check.orientation_only_error_m))


def test_a_non_positive_time_scale_is_refused() -> None:
    with pytest.raises(ExperimentConfigError, match="time scale"):
        time_scaled(pressure_grid_schedule(SEED_GRID_LEVELS_PA), 0.0)
