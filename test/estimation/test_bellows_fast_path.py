"""BellowsEstimator / tip_from_halves (Python floats) against the vectorised estimate_bellows.

The reference is :func:`estimate_bellows` (numpy design matrices, ``compose_halves`` of Eq 6.2 and
scipy's ``Rotation.as_rotvec``). On seeded scans inside and outside the calibrated range, with
NaN / infinite / missing channels, reordered and duplicated channel names and short or long
scans, for one- and two-sensor calibrations: validity and the invalid components are identical,
NaN where the reference has NaN, and every value within ``TOLERANCE`` (rad, m; the values are
O(0.1), so this is ~1e3 ulp; the largest difference seen is ~4e-16).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from softinduct_ros.estimation.bellows import (
    BELLOWS_TARGETS,
    BellowsCalibration,
    BellowsEstimate,
    BellowsEstimator,
    compose_halves,
    estimate_bellows,
    fit_bellows_calibration,
    tip_from_halves,
)
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode, RateMethod

TOLERANCE = 1e-13
# The reference evaluates the design matrix on infinite inputs too (0 * inf in the dot product).
pytestmark = pytest.mark.filterwarnings("ignore:invalid value encountered in matmul:RuntimeWarning")
H = 0.197
CHANNELS = ("L_1a", "L_2a", "L_3b", "L_4b")


def _calibration(sensors: int, seed: int = 0) -> BellowsCalibration:
    rng = np.random.default_rng(seed)
    parts = {t: rng.uniform(-0.3, 0.3, 500) for t in BELLOWS_TARGETS}
    l0 = 1e-5
    circuits = {"L_1a": l0 * (1 + 0.8 * parts["v_a"] + 0.4 * parts["u_a"] ** 2),
                "L_2a": l0 * (1 - 0.8 * parts["u_a"] + 0.4 * parts["v_a"] ** 2),
                "L_3b": l0 * (1 - 0.8 * parts["v_b"] + 0.4 * parts["u_b"] ** 2),
                "L_4b": l0 * (1 + 0.8 * parts["u_b"] + 0.4 * parts["v_b"] ** 2)}
    return fit_bellows_calibration(circuits, parts, sensors=sensors, cable_length_m=H)


def _scans(rng: np.random.Generator, n: int) -> np.ndarray:
    """Circuits up to ~40 % beyond the calibrated span (so some components leave the range), some NaN/inf."""
    x = 1e-5 * (1 + 0.8 * rng.uniform(-0.42, 0.42, (n, 4)))
    x[rng.random(x.shape) < 0.03] = np.nan
    x[rng.random(x.shape) < 0.005] = np.inf
    return x


def _assert_same(ours: BellowsEstimate, reference: BellowsEstimate) -> None:
    assert ours.valid == reference.valid and ours.invalid_components == reference.invalid_components
    np.testing.assert_allclose(ours[:8], reference[:8], rtol=0, atol=TOLERANCE)  # NaN where the reference is NaN


@pytest.mark.parametrize("sensors", [1, 2])
def test_estimates_match_the_vectorised_path(sensors: int) -> None:
    calibration, rng = _calibration(sensors), np.random.default_rng(sensors)
    fast = BellowsEstimator(calibration, CHANNELS)
    valid = 0
    for scan in _scans(rng, 600).tolist():
        ours = fast.estimate(scan)
        _assert_same(ours, estimate_bellows(calibration, CHANNELS, scan))
        valid += ours.valid
    assert 100 < valid < 500  # both branches exercised


@pytest.mark.parametrize("names", [("L_4b", "L_3b", "L_2a", "L_1a"), ("L_1a", "L_2a", "spare", "L_3b", "L_4b"),
                                   ("L_1a", "L_2a", "L_3b"), ("L_1a", "L_2a", "L_1a", "L_3b", "L_4b")])
def test_channel_order_missing_and_duplicate_names_match(names: tuple[str, ...]) -> None:
    calibration, rng = _calibration(2), np.random.default_rng(3)
    fast = BellowsEstimator(calibration, names)
    for scan in (1e-5 * (1 + 0.8 * rng.uniform(-0.3, 0.3, (150, len(names))))).tolist():
        _assert_same(fast.estimate(scan), estimate_bellows(calibration, names, scan))


@pytest.mark.parametrize("length", [0, 2, 3, 5])
def test_short_and_long_scans_are_matched_to_the_first_names(length: int) -> None:
    calibration = _calibration(2)
    names = ("L_1a", "L_2a", "L_3b", "L_3b")  # a short scan keeps the first L_3b, a full one the last
    scan = (1e-5 * (1 + 0.8 * np.array([0.1, -0.05, 0.12, 0.02, 0.0])))[:length].tolist()
    ours = BellowsEstimator(calibration, names).estimate(scan)
    _assert_same(ours, estimate_bellows(calibration, names, scan))


def _quaternion_w(halves: np.ndarray) -> float:
    """Scalar part of ``q_b q_a`` before any sign choice: negative where the product's angle exceeds pi."""
    theta_a, theta_b = np.linalg.norm(halves[:2]), np.linalg.norm(halves[2:])
    axes = np.dot(halves[:2], halves[2:]) / (theta_a * theta_b) if theta_a * theta_b > 0.0 else 0.0
    return math.cos(theta_a / 2) * math.cos(theta_b / 2) - math.sin(theta_a / 2) * math.sin(theta_b / 2) * axes


def test_tip_matches_compose_halves_and_scipy_rotvec_over_large_bends() -> None:
    rng = np.random.default_rng(4)
    halves = np.vstack([rng.uniform(-2.0, 2.0, (1000, 4)), rng.uniform(-1e-9, 1e-9, (100, 4)),
                        np.zeros((1, 4)), [[0.0, 1e-300, 0.0, 0.0]]])
    beyond_pi = 0
    for q in halves:
        w = _quaternion_w(q)
        if abs(w) < 1e-6:  # the rotation vector's sign is ambiguous at an angle of pi
            continue
        beyond_pi += w < 0.0
        pose = compose_halves(*q, H)
        reference = np.concatenate([Rotation.from_matrix(pose[:3, :3]).as_rotvec()[:2], pose[:2, 3]])
        np.testing.assert_allclose(tip_from_halves(*q, H / 2.0), reference, rtol=0, atol=TOLERANCE)
    assert beyond_pi > 50  # the quaternion sign choice is covered


def test_tip_of_equal_halves_is_the_whole_section() -> None:
    """Independent: two equal constant-curvature halves are one section of twice the angle (Eq 6.2)."""
    u, v = 0.1, 0.2
    theta = math.hypot(2 * u, 2 * v)
    tip_u, tip_v, x, _ = tip_from_halves(u, v, u, v, H / 2.0)
    assert (tip_u, tip_v) == pytest.approx((2 * u, 2 * v), abs=1e-15)
    assert x == pytest.approx(H * (1 - math.cos(theta)) / theta * (2 * v) / theta, abs=1e-15)


@pytest.mark.parametrize("sensors", [1, 2])
def test_joint_estimator_bellows_step_matches_the_fast_estimate(sensors: int) -> None:
    """Holds with JointEstimator on either path (estimate_bellows now, BellowsEstimator once wired)."""
    calibration, rng = _calibration(sensors), np.random.default_rng(5)
    config = JointEstimatorConfig(JointMode.BELLOWS, CHANNELS, bellows=calibration,
                                  rate_method=RateMethod.REGRESSION, rate_window=10)
    estimator, fast = JointEstimator(config), BellowsEstimator(calibration, CHANNELS)
    for i, scan in enumerate(_scans(rng, 400).tolist()):
        out, expected = estimator.step(i * 1e-3, scan), fast.estimate(scan)
        np.testing.assert_allclose(out.position, expected[4:6], rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(out.halves + out.lateral_offset_m, expected[:4] + expected[6:8],
                                   rtol=0, atol=TOLERANCE)
        assert out.valid.tolist() == [expected.valid] * 2
        assert ("components outside calibration" in out.status_message) == (not expected.valid)
