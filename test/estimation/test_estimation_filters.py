"""Streaming Butterworth (3rd order, 10 Hz) and the angle/rate Kalman filter."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from softinduct_ros.control.derivatives import DerivativeMethod, WindowedDerivative
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.filters import AngleRateKalman, StreamingButterworth, butterworth_sos

SOS = butterworth_sos(3, 10.0, 1000.0)


def test_sample_by_sample_from_rest_equals_sosfilt_on_the_batch() -> None:
    x = np.random.default_rng(1).normal(size=(300, 2))
    filt = StreamingButterworth(SOS, 2, settle_on_first=False)
    streamed = np.array([filt.update(row) for row in x])
    np.testing.assert_allclose(streamed, signal.sosfilt(SOS, x, axis=0), rtol=1e-12, atol=1e-15)


def test_settled_start_equals_sosfilt_with_steady_state_initial_conditions() -> None:
    x = 5e-6 + 1e-8 * np.random.default_rng(2).normal(size=200)
    filt = StreamingButterworth(SOS, 1)
    streamed = np.array([filt.update([v])[0] for v in x])
    expected, _ = signal.sosfilt(SOS, x, zi=signal.sosfilt_zi(SOS) * x[0])
    np.testing.assert_allclose(streamed, expected, rtol=1e-12)


def test_steady_state_gain_is_one() -> None:
    filt = StreamingButterworth(SOS, 1, settle_on_first=False)
    out = [filt.update([4.2e-6])[0] for _ in range(2000)]
    assert out[-1] == pytest.approx(4.2e-6, rel=1e-9)


def test_attenuates_above_the_cutoff() -> None:
    _, response = signal.sosfreqz(SOS, worN=[10.0, 50.0], fs=1000.0)
    assert abs(response[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-3)
    assert abs(response[1]) < 0.01


def test_non_finite_sample_holds_the_state() -> None:
    filt = StreamingButterworth(SOS, 2)
    filt.update([1.0, 1.0])
    out = filt.update([math.nan, 1.0])
    assert math.isnan(out[0]) and out[1] == pytest.approx(1.0)
    assert filt.update([1.0, 1.0])[0] == pytest.approx(1.0)


def test_cutoff_above_nyquist_is_refused() -> None:
    with pytest.raises(EstimationConfigError, match="Nyquist"):
        butterworth_sos(3, 600.0, 1000.0)


def test_kalman_rate_beats_five_point_moving_average_on_noisy_angle() -> None:
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 4.0, 0.004)
    angle = math.radians(30.0) * np.sin(2 * math.pi * 0.5 * t)
    rate = math.radians(30.0) * 2 * math.pi * 0.5 * np.cos(2 * math.pi * 0.5 * t)
    measured = angle + rng.normal(0.0, math.radians(0.5), t.size)
    kalman, window = AngleRateKalman(), WindowedDerivative(5, DerivativeMethod.MOVING_AVERAGE)
    k_rate = np.array([kalman.update(ti, zi).rate_rad_per_s for ti, zi in zip(t, measured)])
    w_rate = np.array([float(window.update(ti, zi)) for ti, zi in zip(t, measured)])
    tail = t > 1.0
    k_err = np.sqrt(np.mean((k_rate[tail] - rate[tail]) ** 2))
    w_err = np.sqrt(np.mean((w_rate[tail] - rate[tail]) ** 2))
    assert k_err < 0.5 * w_err
    assert k_err < 0.3


def test_kalman_restarts_after_a_gap() -> None:
    kalman = AngleRateKalman()
    kalman.update(0.0, 0.1)
    kalman.update(0.01, 0.2)
    state = kalman.update(5.0, 0.7)
    assert state.angle_rad == 0.7 and state.rate_rad_per_s == 0.0
