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

Pressure gate (revolute joint): the per-muscle angles of Eq 5.3 only describe the joint while
both connections are taut. The seed defines the neutral lengths "without slack but unstretched"
(§5.2.2) and keeps the cables tensioned with the preload ``F_pre`` (Eq 5.8) because a muscle
cannot push; a vented or nearly vented muscle (Eq 5.5 gives no positive force below roughly
0.07 MPa at the neutral length for the simulated muscles, more for Table 5.2's) hangs on a slack
cable at whatever length it relaxes to, and the two angles then disagree by up to ~1.1 rad
without any sensor being biased. :meth:`RedundancyMonitor.update` therefore judges only scans it
is told are judgeable (:func:`taut`: no measured pressure below ``min_pressure_pa``); on
other scans it neither flags nor clears, and restarts the persistence and recovery timers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import EstimationConfigError

__all__ = ["FaultConfig", "FaultStatus", "RedundancyMonitor", "suspects", "taut"]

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
        min_pressure_pa: pressure gate (module docstring): scans with a measured pressure
            below this are not judged (Pa, >= 0; 0 judges every scan). Default 0.08 MPa: the
            simulated muscles' fitted Eq 5.5 gives no force below about 0.07 MPa at the
            neutral length and 2-8 N of tension across +/-30 mm of stroke at 0.08 MPa, while
            the 10 N preload keeps both muscles at about 0.1 MPa or more. Muscles like Table
            5.2's need more (about 0.2 MPa for 10 N): set it from the muscles' calibration.
    """

    threshold: float = math.radians(5.0)
    persistence_s: float = 0.1
    recovery_s: float = 1.0
    blame_ratio: float = 2.0
    min_pressure_pa: float = 0.08e6

    def __post_init__(self) -> None:
        for name in ("threshold", "persistence_s", "recovery_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise EstimationConfigError(f"FaultConfig.{name} must be finite and > 0, got {value}")
        if not (math.isfinite(self.blame_ratio) and self.blame_ratio >= 1.0):
            raise EstimationConfigError(f"FaultConfig.blame_ratio must be >= 1, got {self.blame_ratio}")
        if not (math.isfinite(self.min_pressure_pa) and self.min_pressure_pa >= 0.0):
            raise EstimationConfigError(f"FaultConfig.min_pressure_pa must be finite and >= 0 Pa, got "
                                        f"{self.min_pressure_pa} (0 judges every scan)")


def taut(pressures_pa: ArrayLike, config: FaultConfig) -> bool:
    """Pressure gate: False when a measured pressure is below ``config.min_pressure_pa``.

    An unknown (NaN) pressure does not close the gate: without a pressure measurement there is
    nothing to judge tautness by, and the check keeps working as it does for the continuum.

    Args:
        pressures_pa: measured gauge pressures of the redundant actuators (Pa), shape (n,).
        config: the gate's threshold.
    """
    values = pressures_pa if isinstance(pressures_pa, (tuple, list)) else \
        np.asarray(pressures_pa, dtype=float).ravel().tolist()
    low = config.min_pressure_pa
    return not any(p < low for p in values)


def _blame_pair(a: float, b: float, ref_a: float, ref_b: float, config: FaultConfig) -> tuple[bool, bool]:
    """Two finite estimates ``a, b`` and their values at the last agreement: which are suspect."""
    if abs(a - b) <= config.threshold:
        return False, False
    moved_a, moved_b = abs(a - ref_a), abs(b - ref_b)
    if not (math.isfinite(moved_a) and math.isfinite(moved_b)):
        return True, True
    small, large = (moved_a, moved_b) if moved_a <= moved_b else (moved_b, moved_a)
    if large > config.blame_ratio * small:
        return moved_a == large, moved_b == large
    return True, True


def _pair_suspects(values: FloatArray, reference: FloatArray, config: FaultConfig) -> BoolArray:
    return np.array(_blame_pair(float(values[0]), float(values[1]), float(reference[0]), float(reference[1]),
                                config))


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
        self._reference = [math.nan] * n
        self._suspect_since = [math.nan] * n
        self._agree_since = math.nan
        self._faulty = [False] * n

    @property
    def config(self) -> FaultConfig:
        """The thresholds."""
        return self._config

    def update(self, time_s: float, values: ArrayLike, judge: bool = True) -> FaultStatus:
        """Judge the estimates of one scan (shape (n,)); returns the health after this scan.

        Args:
            time_s: the scan's stamp (s).
            values: the redundant estimates, shape (n,), NaN where unavailable.
            judge: False (e.g. :func:`taut` is False): keep the flags as they are, restart the
                persistence and recovery timers, report nobody suspect.
        """
        v = np.asarray(values, dtype=float).reshape(len(self._reference)).tolist()
        healthy, suspect, spread = self.judge(time_s, v, judge)
        return FaultStatus(np.array(healthy), np.array(suspect), spread)

    def judge(self, time_s: float, values: list[float], judge: bool = True) -> tuple[list[bool], list[bool], float]:
        """:meth:`update` on Python floats: ``(healthy, suspect, spread)`` (the per-scan path)."""
        if not judge:
            return self._skip(values)
        suspect = self._suspects(values)
        faulty = self._faulty
        if any(suspect) and any(faulty) and not all(faulty):
            suspect = list(faulty)  # keep blaming the sensor already flagged
        since, persistence = self._suspect_since, self._config.persistence_s
        for i, is_suspect in enumerate(suspect):
            if not is_suspect:
                since[i] = math.nan
                continue
            if math.isnan(since[i]):
                since[i] = time_s
            if time_s - since[i] >= persistence:
                faulty[i] = True
        if any(suspect):
            self._agree_since = math.nan
        else:
            self._reference = [v if math.isfinite(v) else r for v, r in zip(values, self._reference)]
            self._agree_since = time_s if math.isnan(self._agree_since) else self._agree_since
            if time_s - self._agree_since >= self._config.recovery_s:
                self._faulty = [False] * len(faulty)
        return [not f for f in self._faulty], suspect, _spread(values)

    def _suspects(self, values: list[float]) -> list[bool]:
        finite = [i for i, v in enumerate(values) if math.isfinite(v)]
        if len(finite) == 2:
            i, j = finite
            result = [False] * len(values)
            result[i], result[j] = _blame_pair(values[i], values[j], self._reference[i], self._reference[j],
                                               self._config)
            return result
        if len(finite) < 2:
            return [False] * len(values)
        return suspects(values, self._reference, self._config).tolist()

    def _skip(self, values: list[float]) -> tuple[list[bool], list[bool], float]:
        n = len(values)
        self._suspect_since = [math.nan] * n
        self._agree_since = math.nan
        self._reference = [math.nan] * n
        return [not f for f in self._faulty], [False] * n, _spread(values)


def _spread(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) - min(finite) if finite else math.nan
