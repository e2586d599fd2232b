"""Bellows estimator: Table 6.3 calibrations and Eq 6.2 composition."""

from __future__ import annotations

import numpy as np
import pytest

from softinduct_ros.estimation.bellows import (
    BELLOWS_TARGETS,
    BellowsCalibration,
    compose_halves,
    estimate_bellows,
    fit_bellows_calibration,
)
from softinduct_ros.models.bellows import section_transform

H = 0.197
L0 = 4.0e-6


def _inductances(u_a: np.ndarray, v_a: np.ndarray, u_b: np.ndarray, v_b: np.ndarray) -> dict[str, np.ndarray]:
    """Synthetic circuits: each shortens/lengthens with its own component (Eq 6.3) and is also
    coupled to the orthogonal bend (the effect that makes the two-sensor fit better)."""
    return {
        "L_1a": L0 * (1 + 0.8 * v_a + 0.3 * v_a**2 + 0.6 * u_a**2),
        "L_2a": L0 * (1 - 0.8 * u_a + 0.3 * u_a**2 + 0.6 * v_a**2),
        "L_3b": L0 * (1 - 0.8 * v_b + 0.3 * v_b**2 + 0.6 * u_b**2),
        "L_4b": L0 * (1 + 0.8 * u_b + 0.3 * u_b**2 + 0.6 * v_b**2),
    }


def _data(n: int, seed: int) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    parts = {t: rng.uniform(-0.3, 0.3, n) for t in BELLOWS_TARGETS}
    return _inductances(parts["u_a"], parts["v_a"], parts["u_b"], parts["v_b"]), parts


def test_constant_curvature_halves_compose_to_the_whole_section() -> None:
    np.testing.assert_allclose(compose_halves(0.1, 0.2, 0.1, 0.2, H), section_transform(0.2, 0.4, H), atol=1e-12)


def test_opposite_half_bends_give_a_level_lateral_offset() -> None:
    beta = 0.2
    pose = compose_halves(0.0, -beta, 0.0, beta, H)
    np.testing.assert_allclose(pose[:3, :3], np.eye(3), atol=1e-12)
    assert pose[0, 3] == pytest.approx(2 * (H / 2) * (1 - np.cos(beta)) / beta)


@pytest.mark.parametrize("sensors", [1, 2])
def test_fitted_calibration_recovers_components_on_fresh_data(sensors: int) -> None:
    inductance, parts = _data(2000, 1)
    calibration = fit_bellows_calibration(inductance, parts, sensors=sensors)
    fresh_l, fresh = _data(200, 2)
    rms = np.sqrt(np.mean((calibration.models["v_a"].evaluate(
        np.column_stack([fresh_l[n] for n in calibration.models["v_a"].input_names])) - fresh["v_a"]) ** 2))
    assert rms < (1e-3 if sensors == 2 else 0.1)
    assert rms > (0.0 if sensors == 2 else 1e-3)


def test_estimate_composes_tip_orientation_and_offset() -> None:
    inductance, parts = _data(2000, 3)
    calibration = fit_bellows_calibration(inductance, parts)
    truth = {"u_a": 0.05, "v_a": 0.1, "u_b": 0.05, "v_b": 0.1}
    scan = _inductances(*(np.array([truth[t]]) for t in BELLOWS_TARGETS))
    estimate = estimate_bellows(calibration, list(scan), [float(v[0]) for v in scan.values()])
    assert estimate.valid
    assert estimate.tip_u == pytest.approx(0.1, abs=1e-3) and estimate.tip_v == pytest.approx(0.2, abs=1e-3)
    expected = section_transform(0.1, 0.2, H)
    assert estimate.lateral_offset_x_m == pytest.approx(expected[0, 3], abs=5e-4)


def test_missing_channel_invalidates_the_estimate() -> None:
    inductance, parts = _data(500, 4)
    calibration = fit_bellows_calibration(inductance, parts)
    estimate = estimate_bellows(calibration, ["L_1a", "L_2a", "L_3b"], [L0, L0, L0])
    assert not estimate.valid
    assert estimate.invalid_components == ("u_b", "v_b")


def test_calibration_parameter_round_trip() -> None:
    inductance, parts = _data(300, 5)
    calibration = fit_bellows_calibration(inductance, parts)
    assert BellowsCalibration.from_parameters(calibration.to_parameters()) == calibration
