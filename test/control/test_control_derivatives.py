"""Tests of softinduct_ros.control.derivatives."""

import numpy as np
import pytest

from softinduct_ros.control.derivatives import (
    DerivativeMethod,
    WindowedDerivative,
    mean_difference_rate,
    regression_slope,
)
from softinduct_ros.control.errors import ControlConfigError


def test_regression_slope_of_noisy_line_matches_polyfit():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 0.135, 10)
    v = 2.5 * t + 0.01 * rng.standard_normal(10)
    assert regression_slope(t, v) == pytest.approx(np.polyfit(t, v, 1)[0])


def test_regression_slope_vectorised_over_columns():
    t = np.arange(5.0)
    values = np.column_stack([3.0 * t, -t + 1.0])
    np.testing.assert_allclose(regression_slope(t, values), [3.0, -1.0])


def test_mean_difference_on_uneven_times():
    t = np.array([0.0, 1.0, 3.0])
    v = np.array([0.0, 2.0, 4.0])
    assert mean_difference_rate(t, v) == pytest.approx((2.0 / 1.0 + 2.0 / 2.0) / 2.0)


@pytest.mark.parametrize("method", list(DerivativeMethod))
def test_too_few_samples_give_zero(method):
    window = WindowedDerivative(5, method)
    assert window.update(0.0, 1.0) == 0.0


@pytest.mark.parametrize("method", list(DerivativeMethod))
def test_window_forgets_old_samples(method):
    window = WindowedDerivative(3, method)
    for k, value in enumerate([0.0, 100.0, 0.0, 1.0, 2.0]):
        rate = window.update(float(k), value)
    assert rate == pytest.approx(1.0)
    window.reset()
    assert window.update(10.0, 5.0) == 0.0


def test_window_must_hold_two_samples():
    with pytest.raises(ControlConfigError, match="window = 1 must be an integer >= 2"):
        WindowedDerivative(1, DerivativeMethod.REGRESSION)
