"""Calibration fits: recovery of known coefficients, refusals with reasons, YAML round trip."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from softinduct_ros.estimation.errors import CalibrationFitError, EstimationConfigError
from softinduct_ros.estimation.fits import (
    CalibrationModel,
    ModelKind,
    fit_connection_compliance,
    fit_model,
    force_polynomial_from_model,
    read_ros_parameters,
    score_model,
    term_exponents,
    write_ros_parameters,
)
from softinduct_ros.models.mckibben import ACTUATOR_1_FORCE_POLYNOMIAL, polynomial_force_n

RNG = np.random.default_rng(7)


def _fit(kind: ModelKind, x: np.ndarray, y: np.ndarray) -> CalibrationModel:
    n = 1 if x.ndim == 1 else x.shape[1]
    return fit_model(kind, x, y, input_names=[f"x{i}" for i in range(n)], target_name="y",
                     input_units=["H"] * n, target_unit="m")


def test_linear_fit_recovers_eq_4_2_with_sensor_noise() -> None:
    inductance = RNG.uniform(2.96e-6, 6.88e-6, 400)
    length = -14.68e3 * inductance + 0.333628 + RNG.normal(0.0, 0.48e-3, 400)
    model = _fit(ModelKind.LINEAR, inductance, length)
    assert model.coefficients[0] == pytest.approx(-14.68e3, rel=0.01)
    assert model.coefficients[1] == pytest.approx(0.333628, abs=5e-4)
    assert model.residual_rms == pytest.approx(0.48e-3, rel=0.15)
    assert model.r_squared > 0.999
    assert model.input_min[0] == pytest.approx(inductance.min())


def test_linear2_fit_recovers_table_5_5() -> None:
    x = RNG.uniform(3e-6, 7e-6, (300, 2))
    truth = np.array([31.93e6, -45.11e6, 77.08])
    y = x @ truth[:2] + truth[2] + RNG.normal(0.0, 0.01, 300)
    model = _fit(ModelKind.LINEAR2, x, y)
    np.testing.assert_allclose(model.coefficients, truth, rtol=0.01)


@pytest.mark.parametrize("kind", [ModelKind.POLY4, ModelKind.POLY4_2D])
def test_quartic_fit_reproduces_a_quartic_surface_at_microhenry_scale(kind: ModelKind) -> None:
    n = len(term_exponents(kind)[0])
    x = RNG.uniform(4e-6, 5e-6, (500, n))
    z = (x - 4.5e-6) / 0.5e-6
    y = 0.1 * z[:, 0] ** 4 - 0.2 * z[:, 0] * z[:, -1] + 0.3 * z[:, -1] + 0.05
    model = _fit(kind, x, y)
    assert model.residual_rms < 1e-9
    fresh = RNG.uniform(4e-6, 5e-6, (50, n))
    zf = (fresh - 4.5e-6) / 0.5e-6
    expected = 0.1 * zf[:, 0] ** 4 - 0.2 * zf[:, 0] * zf[:, -1] + 0.3 * zf[:, -1] + 0.05
    np.testing.assert_allclose(model.evaluate(fresh), expected, atol=1e-6)


def test_force_fit_recovers_table_5_2_polynomial() -> None:
    pressure = RNG.uniform(0.1e6, 0.31e6, 600)
    length = RNG.uniform(0.23, 0.28, 600)
    eps = (0.29 - length) / 0.29
    force = polynomial_force_n(ACTUATOR_1_FORCE_POLYNOMIAL, pressure, length) + RNG.normal(0, 0.2, 600)
    model = fit_model(ModelKind.FORCE, np.column_stack([pressure, eps]), force, input_names=["P", "eps"],
                      target_name="F", input_units=["Pa", "1"], target_unit="N")
    poly = force_polynomial_from_model(model, 0.29)
    assert poly.p10_n_per_pa == pytest.approx(ACTUATOR_1_FORCE_POLYNOMIAL.p10_n_per_pa, rel=0.02)
    np.testing.assert_allclose(polynomial_force_n(poly, pressure, length),
                               polynomial_force_n(ACTUATOR_1_FORCE_POLYNOMIAL, pressure, length), atol=0.1)


def test_connection_compliance_recovers_table_5_1_actuator_2() -> None:
    force = RNG.uniform(5.0, 30.0, 200)
    angle = RNG.uniform(-0.5, 0.5, 200)
    contraction = 0.0254 * angle - 0.110e-3 * force + RNG.normal(0, 5e-6, 200)
    model = fit_connection_compliance(contraction, angle, force, -1, 0.0254)
    assert model.coefficients[0] == pytest.approx(0.110e-3, rel=0.02)


@pytest.mark.parametrize(("x", "y", "reason"), [
    (np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 4.0]), "under-determined"),
    (np.full(10, 2e-6), np.arange(10.0), "constant"),
    (np.linspace(1, 2, 10), np.where(np.arange(10) == 4, np.nan, 1.0 + np.arange(10.0)), "NaN"),
    (np.linspace(1, 2, 10), np.ones(10), "target is constant"),
])
def test_fit_refuses_degenerate_data_with_reason(x: np.ndarray, y: np.ndarray, reason: str) -> None:
    kind = ModelKind.POLY4 if reason == "under-determined" else ModelKind.LINEAR
    with pytest.raises(CalibrationFitError, match=reason):
        _fit(kind, x, y)


def test_fit_refuses_collinear_inputs() -> None:
    x = np.linspace(3e-6, 6e-6, 50)
    with pytest.raises(CalibrationFitError, match="degenerate"):
        _fit(ModelKind.LINEAR2, np.column_stack([x, 2.0 * x]), np.sin(x * 1e6))


def test_model_yaml_round_trip(tmp_path: Path) -> None:
    x = RNG.uniform(4e-6, 5e-6, (100, 2))
    model = _fit(ModelKind.POLY4_2D, x, x[:, 0] * 1e6 + (x[:, 1] * 1e6) ** 2)
    path = tmp_path / "cal.yaml"
    write_ros_parameters(path, "joint_estimator", {f"models.v_a.{k}": v for k, v in model.to_parameters().items()})
    flat = read_ros_parameters(path, "joint_estimator")
    loaded = CalibrationModel.from_parameters({k.removeprefix("models.v_a."): v for k, v in flat.items()})
    assert loaded == model
    assert "ros__parameters" in path.read_text()


def test_model_from_parameters_names_missing_key() -> None:
    with pytest.raises(EstimationConfigError, match="'coefficients'"):
        CalibrationModel.from_parameters({"kind": "linear"})


def test_score_model_on_held_out_data() -> None:
    x = np.linspace(3e-6, 6e-6, 20)
    model = _fit(ModelKind.LINEAR, x, 2.0 * x + 1.0)
    result = score_model(model, x, 2.0 * x + 1.0 + 1e-3)
    assert result.residual_rms == pytest.approx(1e-3)
    assert math.isfinite(result.r_squared)


def test_in_range_honours_margin() -> None:
    x = np.linspace(3e-6, 6e-6, 20)
    model = _fit(ModelKind.LINEAR, x, 2.0 * x)
    assert list(model.in_range([6.05e-6, 2.0e-6], margin_fraction=0.02)) == [True, False]
