"""ScalarModel (one sample on Python floats) against CalibrationModel's vectorised evaluate / in_range.

Range decisions must be identical (the same float operations); values agree to rounding, which is
bounded here by ``TOLERANCE`` times ``sum_j |c_j z^e_j|`` (the size of the terms being summed),
computed independently from :func:`term_exponents`.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.fits import CalibrationModel, ModelKind, ScalarModel, fit_model, term_exponents

TOLERANCE = 1e-14
MARGIN = 0.05
# Inputs per kind in SI units (H, or Pa and a contraction ratio for FORCE); the linear kinds are raw.
_RANGES = {ModelKind.LINEAR: [(3e-6, 7e-6)], ModelKind.LINEAR2: [(3e-6, 7e-6), (2.9e-6, 6.9e-6)],
           ModelKind.POLY4: [(6e-6, 1.4e-5)], ModelKind.POLY4_2D: [(6e-6, 1.4e-5), (7e-6, 1.3e-5)],
           ModelKind.FORCE: [(0.0, 4e5), (0.0, 0.25)]}


def _model(kind: ModelKind, seed: int) -> CalibrationModel:
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(low, high, 300) for low, high in _RANGES[kind]])
    z = (x - x.mean(axis=0)) / np.ptp(x, axis=0)
    y = np.sin(3.0 * z[:, 0]) + z[:, -1] ** 3 + 0.01 * rng.standard_normal(300)
    names = [f"x{i}" for i in range(x.shape[1])]
    return fit_model(kind, x, y, input_names=names, target_name="y", input_units=["H"] * len(names),
                     target_unit="rad")


def _samples(model: CalibrationModel, rng: np.random.Generator, n: int) -> np.ndarray:
    """Inside and up to 30 % outside the calibrated range, with NaN, +-inf and the exact widened bounds."""
    low, high = np.array(model.input_min), np.array(model.input_max)
    span = high - low
    x = low + span * rng.uniform(-0.3, 1.3, (n, low.size))
    x[rng.random(x.shape) < 0.03] = np.nan
    x[rng.random(x.shape) < 0.01] = np.inf
    x[rng.random(x.shape) < 0.01] = -np.inf
    edges = np.concatenate([low - MARGIN * span, high + MARGIN * span])
    for k, edge in enumerate(edges):  # the widened bounds and one ulp beyond them
        column = k % low.size
        for value in (edge, np.nextafter(edge, -np.inf), np.nextafter(edge, np.inf)):
            row = x[rng.integers(n)].copy()
            row[column] = value
            x = np.vstack([x, row])
    return x


def _term_size(model: CalibrationModel, x: np.ndarray) -> float:
    z = (x - np.array(model.input_offset)) / np.array(model.input_scale)
    return sum(abs(c) * math.prod(abs(zi) ** e for zi, e in zip(z, exps))
               for c, exps in zip(model.coefficients, term_exponents(model.kind)))


@pytest.mark.parametrize("kind", list(ModelKind))
def test_range_decisions_are_identical(kind: ModelKind) -> None:
    model = _model(kind, 1)
    scalar = ScalarModel(model, MARGIN)
    x = _samples(model, np.random.default_rng(2), 2000)
    ours = [scalar.in_range(row.tolist()) for row in x]
    np.testing.assert_array_equal(ours, model.in_range(x, MARGIN))
    assert 0 < sum(ours) < len(ours)


@pytest.mark.parametrize("kind", list(ModelKind))
def test_values_agree_to_rounding_inside_and_outside_the_range(kind: ModelKind) -> None:
    model = _model(kind, 3)
    scalar = ScalarModel(model)
    x = _samples(model, np.random.default_rng(4), 2000)
    x = x[np.all(np.isfinite(x), axis=1)]
    reference = model.evaluate(x)
    for row, expected in zip(x, reference):
        assert abs(scalar.evaluate(row.tolist()) - expected) <= TOLERANCE * max(1.0, _term_size(model, row))


@pytest.mark.parametrize("kind", list(ModelKind))
def test_nan_input_gives_nan(kind: ModelKind) -> None:
    model = _model(kind, 5)
    x = [math.nan] * len(model.input_names)
    assert math.isnan(ScalarModel(model).evaluate(x)) and math.isnan(float(model.evaluate([x])[0]))


def test_seed_eq_4_2_line_is_reproduced() -> None:
    """An independent check: ``l = -14.68e6 L + 0.333628`` (Eq 4.2, mm/H form in m) at 5 uH."""
    model = CalibrationModel(ModelKind.LINEAR, (-14.68e3, 0.333628), ("L",), "l", ("H",), "m", (2.96e-6,),
                             (6.88e-6,), (0.0,), (1.0,))
    assert ScalarModel(model).evaluate([5e-6]) == pytest.approx(0.333628 - 14.68e3 * 5e-6, rel=1e-15)
