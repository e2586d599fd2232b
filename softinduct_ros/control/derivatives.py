"""Rate estimates over a sliding window of samples (shared by control and estimation).

Two estimators from the seed:

- ``MOVING_AVERAGE``: the mean of the last ``n - 1`` finite differences ``dv_k / dt_k``
  (the revolute joint filtered its ``e_dot`` with a five-point moving average, Ch V §5.2.4);
- ``REGRESSION``: the least-squares slope of a line through the last ``n`` samples
  (the bellows joint estimated ``e_dot`` by linear regression over 10 samples, Ch VI §6.4.3).

The pure functions take ``times_s`` of shape (n,) and ``values`` of shape (n,) or (n, k) and
return a rate of shape () or (k,), in value units per second. Fewer than two samples, or no
spread in time, give a zero rate.
"""

from __future__ import annotations

import enum
import itertools
from collections import deque

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.checks import require_int_at_least

__all__ = [
    "DerivativeMethod",
    "WindowedDerivative",
    "mean_difference_rate",
    "regression_slope",
    "windowed_rate",
]

FloatArray = NDArray[np.float64]


class DerivativeMethod(enum.Enum):
    """Which windowed rate estimator to use."""

    MOVING_AVERAGE = "moving_average"
    REGRESSION = "regression"


def _as_samples(times_s: ArrayLike, values: ArrayLike) -> tuple[FloatArray, FloatArray]:
    t = np.asarray(times_s, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.ndim != 1 or v.shape[:1] != t.shape:
        raise ValueError(
            f"times_s shape {t.shape} and values shape {v.shape} do not match on axis 0"
        )
    return t, v


def mean_difference_rate(times_s: ArrayLike, values: ArrayLike) -> FloatArray:
    """Mean of the finite differences ``(v[k+1] - v[k]) / (t[k+1] - t[k])`` (zero-dt pairs skipped)."""
    t, v = _as_samples(times_s, values)
    dt = np.diff(t)
    keep = dt > 0.0
    if not np.any(keep):
        return np.zeros(v.shape[1:])
    rates = np.diff(v, axis=0)[keep] / dt[keep].reshape((-1,) + (1,) * (v.ndim - 1))
    return np.mean(rates, axis=0)


def regression_slope(times_s: ArrayLike, values: ArrayLike) -> FloatArray:
    """Least-squares slope of ``values`` against ``times_s`` (Ch VI §6.4.3)."""
    t, v = _as_samples(times_s, values)
    tc = t - np.mean(t)
    spread = float(np.dot(tc, tc))
    if t.size < 2 or spread == 0.0:
        return np.zeros(v.shape[1:])
    return np.tensordot(tc, v - np.mean(v, axis=0), axes=(0, 0)) / spread


_ESTIMATORS = {
    DerivativeMethod.MOVING_AVERAGE: mean_difference_rate,
    DerivativeMethod.REGRESSION: regression_slope,
}


def windowed_rate(times_s: ArrayLike, values: ArrayLike, method: DerivativeMethod) -> FloatArray:
    """Rate of ``values`` with the chosen estimator (see module docstring)."""
    return _ESTIMATORS[method](times_s, values)


def _numpy_sum(values: list[float], pairwise: bool) -> float:
    """``np.sum`` of ``values`` in numpy's order: sequential along axis 0 of an (n, k > 1) array
    (``pairwise`` False) or, for a contiguous run, pairwise in 8 interleaved partial sums from 8 items."""
    if not pairwise or len(values) < 8:
        total = values[0]
        for value in values[1:]:
            total += value
        return total
    partial = values[:8]
    end = len(values) - len(values) % 8
    for start in range(8, end, 8):
        partial = [p + v for p, v in zip(partial, values[start:start + 8])]
    total = ((partial[0] + partial[1]) + (partial[2] + partial[3])) + ((partial[4] + partial[5]) + (partial[6] + partial[7]))
    for value in values[end:]:
        total += value
    return total


def _mean_difference_values(times: list[float], columns: list[list[float]]) -> list[float]:
    """:func:`mean_difference_rate` on Python floats, one list of samples per component (numpy
    sums the window's rates pairwise when there is one component, else sequentially)."""
    pairwise = len(columns) == 1
    steps = [(k, t1 - t0) for k, (t0, t1) in enumerate(itertools.pairwise(times)) if t1 - t0 > 0.0]
    if not steps:
        return [0.0] * len(columns)
    return [_numpy_sum([(col[k + 1] - col[k]) / dt for k, dt in steps], pairwise) / len(steps) for col in columns]


def _regression_values(times: list[float], columns: list[list[float]]) -> list[float]:
    """:func:`regression_slope` on Python floats (same sums; BLAS may order them differently)."""
    n = len(times)
    mean_t = _numpy_sum(times, True) / n
    centred = [t - mean_t for t in times]
    spread = sum(c * c for c in centred)
    if n < 2 or spread == 0.0:
        return [0.0] * len(columns)
    slopes = []
    for col in columns:
        mean_v = _numpy_sum(col, len(columns) == 1) / n
        slopes.append(sum(c * (v - mean_v) for c, v in zip(centred, col)) / spread)
    return slopes


class WindowedDerivative:
    """Stateful sliding window of the last ``window`` samples around :func:`windowed_rate`.

    Args:
        window: Number of samples in the window (>= 2): 5 for the revolute moving average,
            10 for the bellows regression.
        method: Estimator.

    The window holds Python floats and the rates are computed on them (numpy's per-call cost
    on a handful of samples was most of a control cycle): the moving average bitwise as
    :func:`mean_difference_rate` computes it, the regression to rounding (BLAS sums in its own
    order).
    """

    def __init__(self, window: int, method: DerivativeMethod) -> None:
        require_int_at_least("WindowedDerivative", "window", window, 2)
        self._method = method
        self._times: deque[float] = deque(maxlen=window)
        self._values: deque[tuple[float, ...]] = deque(maxlen=window)

    def update(self, time_s: float, value: ArrayLike) -> FloatArray:
        """Add a sample and return the rate over the window (zero until two samples are held)."""
        v = np.asarray(value, dtype=float)
        return np.array(self.update_values(time_s, v.ravel().tolist())).reshape(v.shape)

    def update_values(self, time_s: float, values: list[float]) -> list[float]:
        """:meth:`update` on Python floats: one rate per component of ``values`` (s⁻¹ × units)."""
        self._times.append(float(time_s))
        self._values.append(tuple(values))
        columns = [list(column) for column in zip(*self._values)]
        if self._method is DerivativeMethod.MOVING_AVERAGE:
            return _mean_difference_values(list(self._times), columns)
        return _regression_values(list(self._times), columns)
    def reset(self) -> None:
        """Forget all samples (the next rate is zero)."""
        self._times.clear()
        self._values.clear()
