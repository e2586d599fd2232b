"""Time alignment of calibration inputs and ground truth, and the fit/verification split.

Ground truth (e.g. ``/sim/actuator_lengths``, ``/sim/ground_truth``) is interpolated linearly at
the input stamps (the inductance scans). The alignment residual reports what the interpolation
did: the largest gap to the nearest ground-truth sample and the RMS difference between the
interpolated and the nearest-sample value (both small when the truth is sampled densely).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import CalibrationFitError

__all__ = ["Alignment", "align_to", "holdout_split"]

FloatArray = NDArray[np.float64]


class Alignment(NamedTuple):
    """Ground truth at the query times (NaN outside its time span) and the alignment residual.

    Attributes:
        values: interpolated truth, shape (N,).
        max_gap_s: largest distance from a query time to the nearest truth sample (s).
        residual_rms: RMS of (interpolated - nearest-sample truth), truth units.
    """

    values: FloatArray
    max_gap_s: float
    residual_rms: float


def align_to(truth_time_s: ArrayLike, truth: ArrayLike, query_time_s: ArrayLike) -> Alignment:
    """Interpolate ``truth`` (sampled at ``truth_time_s``) at ``query_time_s``.

    Raises:
        CalibrationFitError: fewer than two finite truth samples, or no overlap in time.
    """
    t, y, q = (np.asarray(a, dtype=float).reshape(-1) for a in (truth_time_s, truth, query_time_s))
    keep = np.isfinite(t) & np.isfinite(y)
    t, y = t[keep], y[keep]
    order = np.argsort(t, kind="stable")
    t, y = t[order], y[order]
    if t.size < 2:
        raise CalibrationFitError(f"ground truth has {t.size} finite sample(s); need >= 2 to align")
    inside = (q >= t[0]) & (q <= t[-1])
    if not np.any(inside):
        raise CalibrationFitError(
            f"inputs ({q.min():.3f}-{q.max():.3f} s) and ground truth ({t[0]:.3f}-{t[-1]:.3f} s) do not "
            "overlap in time; record them in the same bag")
    values = np.where(inside, np.interp(q, t, y), np.nan)
    nearest = np.clip(np.searchsorted(t, q), 1, t.size - 1)
    pick = np.where(np.abs(q - t[nearest - 1]) <= np.abs(t[nearest] - q), nearest - 1, nearest)
    gaps = np.abs(q - t[pick])[inside]
    residual = (values - y[pick])[inside]
    return Alignment(values, float(gaps.max()), float(math.sqrt(np.mean(residual**2))))


def holdout_split(n: int, fraction: float) -> tuple[slice, slice]:
    """Fit and verification slices: the last ``fraction`` of ``n`` time-ordered samples is held out.

    Raises:
        CalibrationFitError: ``fraction`` outside (0, 1).
    """
    if not 0.0 < fraction < 1.0:
        raise CalibrationFitError(f"hold-out fraction {fraction} must be in (0, 1); e.g. 0.25")
    cut = round(n * (1.0 - fraction))
    return slice(0, cut), slice(cut, n)
