"""Tracking metrics of the seed's step protocols (§5.2.3, §5.3.3, §6.4.3).

The reference is piecewise constant: each step lasts ``T`` seconds (10 s in the seed); the first
half of a step is the transient, the second half the steady state, and the metric of each half is
the RMS of (reference - ground truth). The seed reports the mean and standard deviation of those
per-step RMS values (Tables 5.3 discussion, 5.6, 6.5). For a multi-joint reference (the bellows
joint's u, v) the error of a sample is the Euclidean norm of the per-joint errors, which equals
the orientation error angle to first order.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.errors import ConfigurationError

__all__ = ["StepMetrics", "TrackingReport", "reference_steps", "tracking_report"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StepMetrics:
    """One reference step: its window, its value and the RMS errors of its two halves (rad)."""

    index: int
    start_s: float
    end_s: float
    reference_rad: tuple[float, ...]
    transient_rms_rad: float
    steady_rms_rad: float


@dataclass(frozen=True)
class TrackingReport:
    """Per-step metrics and their mean and standard deviation over steps (rad)."""

    steps: tuple[StepMetrics, ...]

    def _values(self, attribute: str) -> FloatArray:
        return np.array([getattr(step, attribute) for step in self.steps], dtype=float)

    @property
    def steady_mean_rad(self) -> float:
        """Mean over steps of the steady-state RMS error."""
        return float(np.nanmean(self._values("steady_rms_rad")))

    @property
    def steady_sd_rad(self) -> float:
        """Standard deviation over steps of the steady-state RMS error."""
        return float(np.nanstd(self._values("steady_rms_rad"), ddof=1)) if len(self.steps) > 1 else 0.0

    @property
    def transient_mean_rad(self) -> float:
        """Mean over steps of the transient RMS error."""
        return float(np.nanmean(self._values("transient_rms_rad")))

    @property
    def transient_sd_rad(self) -> float:
        """Standard deviation over steps of the transient RMS error."""
        return float(np.nanstd(self._values("transient_rms_rad"), ddof=1)) if len(self.steps) > 1 else 0.0


def reference_steps(time_s: ArrayLike, reference: ArrayLike, min_step_s: float = 0.5) -> list[tuple[float, float]]:
    """Windows ``(start_s, end_s)`` over which a sampled reference stays constant.

    Args:
        time_s: sample times, shape (N,), increasing.
        reference: samples, shape (N,) or (N, J).
        min_step_s: shorter constant stretches are not steps (e.g. the final message).
    """
    t = np.asarray(time_s, dtype=float)
    values = np.asarray(reference, dtype=float).reshape(len(t), -1)
    if len(t) < 2:
        raise ConfigurationError(f"a reference of {len(t)} sample(s) has no steps")
    changes = np.flatnonzero(np.any(np.diff(values, axis=0) != 0.0, axis=1)) + 1
    bounds = np.concatenate(([0], changes, [len(t)]))
    windows = []
    for first, stop in itertools.pairwise(bounds):
        start_s = t[first]
        end_s = t[stop] if stop < len(t) else t[-1]
        if end_s - start_s >= min_step_s:
            windows.append((float(start_s), float(end_s)))
    return windows


def _rms_norm(errors: FloatArray) -> float:
    if errors.size == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(errors**2, axis=1))))


def tracking_report(
    reference_time_s: ArrayLike,
    reference: ArrayLike,
    truth_time_s: ArrayLike,
    truth: ArrayLike,
    windows: Sequence[tuple[float, float]] | None = None,
) -> TrackingReport:
    """Per-step transient and steady-state RMS of (reference - ground truth).

    The reference is sampled-and-held at the ground-truth times (it is piecewise constant).

    Args:
        reference_time_s, reference: the commanded reference, shapes (N,), (N,) or (N, J), rad.
        truth_time_s, truth: the ground truth, shapes (M,), (M,) or (M, J), rad.
        windows: step windows; default :func:`reference_steps` of the reference.
    """
    t_ref = np.asarray(reference_time_s, dtype=float)
    ref = np.asarray(reference, dtype=float).reshape(len(t_ref), -1)
    t_true = np.asarray(truth_time_s, dtype=float)
    true = np.asarray(truth, dtype=float).reshape(len(t_true), -1)
    if ref.shape[1] != true.shape[1]:
        raise ConfigurationError(f"reference has {ref.shape[1]} joint(s), ground truth {true.shape[1]}")
    held = ref[np.clip(np.searchsorted(t_ref, t_true, side="right") - 1, 0, len(t_ref) - 1)]
    errors = held - true
    steps = []
    for index, (start, end) in enumerate(windows if windows is not None else reference_steps(t_ref, ref)):
        middle = 0.5 * (start + end)
        transient = (t_true >= start) & (t_true < middle)
        steady = (t_true >= middle) & (t_true < end)
        value = ref[np.clip(np.searchsorted(t_ref, middle, side="right") - 1, 0, len(t_ref) - 1)]
        steps.append(StepMetrics(index, start, end, tuple(float(v) for v in value),
                                 _rms_norm(errors[transient]), _rms_norm(errors[steady])))
    if not steps:
        raise ConfigurationError("the reference contains no step of at least 0.5 s")
    return TrackingReport(tuple(steps))
