"""Per-half calibration targets from the measured tip pose (estimation.halves, Eq 6.2 inverted)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.bellows import BELLOWS_TARGETS
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.halves import (
    HalfTargets,
    PoseSolverConfig,
    calibration_halves,
    halves_from_pose,
    imu_split_halves,
    plate_pose,
)
from softinduct_ros.sim.bellows_joint import imu_rotation_vector


def _instruments(halves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IMU ``u, v`` (the bed's own reading of the plate rotation) and plate position of true halves."""
    poses = plate_pose(halves)
    imu = np.array([imu_rotation_vector(p[:3, :3]) for p in poses])
    return imu[:, 0], imu[:, 1], poses[:, :3, 3]


def _uneven_halves(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).uniform(-0.3, 0.3, (n, 4))
    q[0] = 0.0  # straight
    q[1] = [1e-9, -1e-9, -1e-9, 1e-9]  # straight to rounding
    q[2] = [0.0, -0.14, 0.0, 0.14]  # level plate, displaced towards bellows 1 (§6.4.2)
    return q


def test_noise_free_poses_give_the_true_halves_down_to_straight() -> None:
    truth = _uneven_halves(200)
    solution = halves_from_pose(*_instruments(truth))
    assert solution.converged.all() and solution.valid.all()
    np.testing.assert_allclose(solution.halves_rad, truth, atol=1e-9)


def test_the_imu_split_misses_a_level_displaced_joint_that_the_pose_solve_sees() -> None:
    truth = np.array([[0.0, -0.14, 0.0, 0.14]])
    u, v, position = _instruments(truth)
    np.testing.assert_allclose(imu_split_halves(u, v), 0.0, atol=1e-12)
    assert position[0, 0] > 10e-3  # ~14 mm to the side
    np.testing.assert_allclose(halves_from_pose(u, v, position).halves_rad, truth, atol=1e-9)


def test_instrument_noise_gives_unbiased_targets_of_the_expected_spread() -> None:
    truth = _uneven_halves(2000, seed=1)
    u, v, position = _instruments(truth)
    rng = np.random.default_rng(2)
    config = PoseSolverConfig()
    noisy = (u + rng.normal(0.0, config.orientation_noise_rad, u.size),
             v + rng.normal(0.0, config.orientation_noise_rad, v.size),
             position + rng.normal(0.0, config.position_noise_m, position.shape))
    error = halves_from_pose(*noisy, config).halves_rad - truth
    # first order: a half's share moves by ~position noise / (h/2) = 0.2 mm / 98.5 mm = 2 mrad
    spread = config.position_noise_m / (config.cable_length_m / 2.0)
    assert np.all(np.abs(np.mean(error, axis=0)) < 0.1 * spread)
    assert np.all(np.std(error, axis=0) < 2.0 * spread)


def test_an_inconsistent_sample_is_rejected_and_the_others_kept() -> None:
    u, v, position = _instruments(_uneven_halves(20))
    position[5, 2] += 5e-3  # a marker glitch along the cable: no pair of halves explains it
    solution = halves_from_pose(u, v, position)
    assert solution.residual_sigma[5] > PoseSolverConfig().max_residual_sigma
    assert not solution.valid[5] and solution.valid[np.arange(20) != 5].all()


def test_non_finite_instruments_give_nan_targets_only_there() -> None:
    u, v, position = _instruments(_uneven_halves(10))
    u[3], position[7, 0] = math.nan, math.nan
    solution = halves_from_pose(u, v, position)
    assert np.flatnonzero(~solution.valid).tolist() == [3, 7]
    assert math.isnan(solution.residual_sigma[3])


def test_mismatched_shapes_are_refused() -> None:
    with pytest.raises(EstimationConfigError, match=r"positions \(N, 3\)"):
        halves_from_pose(np.zeros(4), np.zeros(4), np.zeros((4, 2)))


@pytest.mark.parametrize("field", ["position_noise_m", "orientation_noise_rad", "cable_length_m", "max_residual_sigma"])
def test_a_non_positive_solver_setting_is_refused(field: str) -> None:
    with pytest.raises(EstimationConfigError, match=field):
        PoseSolverConfig(**{field: 0.0})


def test_the_seeds_targets_split_the_imu_reading_in_halves() -> None:
    targets = calibration_halves(HalfTargets.IMU_SPLIT, [0.2, -0.1], [0.04, 0.0])
    assert tuple(targets) == BELLOWS_TARGETS
    np.testing.assert_allclose(targets["u_a"], [0.1, -0.05])
    np.testing.assert_allclose(targets["v_b"], [0.02, 0.0])


def test_pose_targets_come_from_the_pose_solve() -> None:
    truth = _uneven_halves(30, seed=3)
    targets = calibration_halves(HalfTargets.POSE, *_instruments(truth))
    np.testing.assert_allclose(np.column_stack([targets[t] for t in BELLOWS_TARGETS]), truth, atol=1e-9)


def test_pose_targets_without_a_position_are_refused() -> None:
    with pytest.raises(EstimationConfigError, match="plate position"):
        calibration_halves(HalfTargets.POSE, [0.1], [0.0])
