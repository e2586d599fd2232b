"""Tracking metrics: step detection and per-half RMS against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest

from softinduct_ros.errors import ConfigurationError
from softinduct_ros.experiments.metrics import reference_steps, tracking_report


def _protocol(levels: list[float], step_s: float = 10.0, rate_hz: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, step_s * len(levels), 1.0 / rate_hz)
    return t, np.asarray(levels)[np.minimum((t // step_s).astype(int), len(levels) - 1)]


def test_steps_are_found_at_reference_changes() -> None:
    t, ref = _protocol([0.1, -0.2, 0.3])
    windows = reference_steps(t, ref)
    assert len(windows) == 3
    np.testing.assert_allclose([w[0] for w in windows], [0.0, 10.0, 20.0])
    np.testing.assert_allclose(windows[1][1], 20.0)


def test_rms_of_each_half_matches_a_hand_computation() -> None:
    t, ref = _protocol([0.1, -0.2])
    truth = ref.copy()
    transient = (t % 10.0) < 5.0
    truth[transient] -= 0.02  # constant 0.02 rad transient error
    truth[~transient] += 0.01 * np.sign(np.sin(40 * t[~transient]) + 1e-12)  # +-0.01 rad square wave
    report = tracking_report(t, ref, t, truth)
    assert len(report.steps) == 2
    for step in report.steps:
        assert step.transient_rms_rad == pytest.approx(0.02, rel=1e-9)
        assert step.steady_rms_rad == pytest.approx(0.01, rel=1e-9)
    assert report.steady_mean_rad == pytest.approx(0.01)
    assert report.steady_sd_rad == pytest.approx(0.0, abs=1e-12)


def test_two_joint_error_is_the_norm_of_the_joint_errors() -> None:
    t, u = _protocol([0.1, 0.2])
    ref = np.column_stack([u, -u])
    truth = ref + np.array([0.03, 0.04])
    report = tracking_report(t, ref, t, truth)
    assert report.steps[0].steady_rms_rad == pytest.approx(0.05)


def test_reference_is_held_between_its_samples() -> None:
    t_ref, ref = _protocol([0.1, -0.2], rate_hz=10.0)
    t_true = np.arange(0.0, 20.0, 0.001)
    truth = np.where(t_true < 10.0, 0.1, -0.2)
    report = tracking_report(t_ref, ref, t_true, truth)
    assert report.steady_mean_rad == pytest.approx(0.0, abs=1e-12)


def test_mismatched_joint_counts_are_refused() -> None:
    t, ref = _protocol([0.1, 0.2])
    with pytest.raises(ConfigurationError, match="reference has 1 joint"):
        tracking_report(t, ref, t, np.column_stack([ref, ref]))


def test_a_reference_without_steps_is_refused() -> None:
    with pytest.raises(ConfigurationError, match="no step"):
        tracking_report([0.0, 0.1], [0.0, 1.0], [0.0, 0.1], [0.0, 1.0])
