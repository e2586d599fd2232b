"""Redundant-sensor fault detection (seed §7.2: opposite sensors expose a biased sensor).

Several actuators estimate the same joint quantity (the two muscles of the revolute joint or of
the continuum manipulator each give an angle, Eqs 5.3 and 5.10). A sensor biased by, e.g., metal
nearby makes its estimate disagree with its partners'. Rules:

- three or more estimates: a sensor is *suspect* while its estimate is more than ``threshold``
  from the median of the others;
- two estimates: when they differ by more than ``threshold``, the suspect is the one that moved
  more since the last sample at which they agreed (a bias appears as a jump of one sensor,
  while real motion moves both). If both moved alike, neither can be blamed: both are suspect.

A sensor suspect for ``persistence_s`` is flagged faulty; it is cleared after the estimates
agree again for ``recovery_s``. Estimates that are NaN are not judged (their validity already
excludes them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import EstimationConfigError

__all__ = ["FaultConfig", "FaultStatus", "RedundancyMonitor", "suspects"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class FaultConfig:
    """Thresholds of :class:`RedundancyMonitor`.

    Attributes:
        threshold: largest tolerated disagreement (units of the estimates; rad for angles).
        persistence_s: how long a sensor must be suspect before it is flagged (s).
        recovery_s: how long the estimates must agree before a flag is cleared (s).
        blame_ratio: two-sensor case: the suspect must have moved this many times more than
            its partner since they last agreed (else both are suspect).
    """

    threshold: float = math.radians(5.0)
    persistence_s: float = 0.1
    recovery_s: float = 1.0
    blame_ratio: float = 2.0

    def __post_init__(self) -> None:
        for name in ("threshold", "persistence_s", "recovery_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise EstimationConfigError(f"FaultConfig.{name} must be finite and > 0, got {value}")
        if not (math.isfinite(self.blame_ratio) and self.blame_ratio >= 1.0):
            raise EstimationConfigError(f"FaultConfig.blame_ratio must be >= 1, got {self.blame_ratio}")


def _pair_suspects(values: FloatArray, reference: FloatArray, config: FaultConfig) -> BoolArray:
    if abs(values[0] - values[1]) <= config.threshold:
        return np.zeros(2, dtype=bool)
    moved = np.abs(values - reference)
    if not np.all(np.isfinite(moved)):
        return np.ones(2, dtype=bool)
    small, large = np.sort(moved)
    if large > config.blame_ratio * small:
        return moved == large
    return np.ones(2, dtype=bool)


def suspects(values: ArrayLike, reference: ArrayLike, config: FaultConfig) -> BoolArray:
    """Which finite estimates disagree with their partners now (see the module rules).

    Args:
        values: current estimates, shape (n,), NaN where unavailable.
        reference: two-sensor case: the estimates at their last agreement, shape (n,).
        config: thresholds.
    """
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    result = np.zeros(v.size, dtype=bool)
    if finite.sum() == 2:
        result[finite] = _pair_suspects(v[finite], np.asarray(reference, dtype=float)[finite], config)
    elif finite.sum() >= 3:
        for i in np.flatnonzero(finite):
            others = v[finite & (np.arange(v.size) != i)]
            result[i] = abs(v[i] - np.median(others)) > config.threshold
    return result


class FaultStatus(NamedTuple):
    """Per-sensor health (False = flagged faulty), current suspicion and disagreement spread."""

    healthy: BoolArray
    suspect: BoolArray
    spread: float


class RedundancyMonitor:
    """Stateful persistence / recovery around :func:`suspects` for ``n`` redundant estimates."""

    def __init__(self, n: int, config: FaultConfig = FaultConfig()) -> None:
        if n < 2:
            raise EstimationConfigError(f"redundancy needs >= 2 estimates of one quantity, got {n}")
        self._config = config
        self._reference = np.full(n, np.nan)
        self._suspect_since = np.full(n, np.nan)
        self._agree_since = math.nan
        self._faulty = np.zeros(n, dtype=bool)

    def update(self, time_s: float, values: ArrayLike) -> FaultStatus:
        """Judge the estimates of one scan (shape (n,)); returns the health after this scan."""
        v = np.asarray(values, dtype=float).reshape(self._reference.size)
        suspect = suspects(v, self._reference, self._config)
        if np.any(suspect) and np.any(self._faulty) and not np.all(self._faulty):
            suspect = self._faulty.copy()  # keep blaming the sensor already flagged
        self._suspect_since = np.where(suspect, np.where(np.isnan(self._suspect_since), time_s,
                                                         self._suspect_since), np.nan)
        self._faulty |= suspect & (time_s - self._suspect_since >= self._config.persistence_s)
        if np.any(suspect):
            self._agree_since = math.nan
        else:
            self._reference = np.where(np.isfinite(v), v, self._reference)
            self._agree_since = time_s if math.isnan(self._agree_since) else self._agree_since
            if time_s - self._agree_since >= self._config.recovery_s:
                self._faulty[:] = False
        finite = v[np.isfinite(v)]
        spread = float(np.ptp(finite)) if finite.size else math.nan
        return FaultStatus(~self._faulty, suspect, spread)
