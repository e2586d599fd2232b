"""Revolute joint angle from two antagonistic muscles, with compliance compensation (Ch V §5.2).

Per actuator ``i`` (1, 2):

1. contraction from the measured length (Eq 5.1): ``x1 = l1_neutral - l1``, ``x2 = l2 - l2_neutral``;
2. force from the measured pressure and length (Eq 5.5, clipped at 0 N: a muscle cannot push);
3. angle with the connection stretch removed (Eq 5.3 solved for alpha):
   ``alpha_1 = (x1 - F1/k1) / r``, ``alpha_2 = (x2 + F2/k2) / r``
   (uncompensated: ``alpha_i = x_i / r``).

The fused angle is the mean of the healthy actuators' estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_CALIBRATION,
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_CALIBRATION,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    PULLEY_RADIUS_M,
    ActuatorCalibration,
    ForcePolynomial,
    angle_from_contraction_rad,
    polynomial_force_n,
)

__all__ = [
    "EQ_5_1_SIGNS",
    "SEED_NEUTRAL_LENGTHS_M",
    "RevoluteConfig",
    "RevoluteEstimate",
    "ScalarRevolute",
    "contraction_from_length_m",
    "estimate_revolute",
]

FloatArray = NDArray[np.float64]

#: Eq 5.1: ``x_i = sign_i (l_i - l_i_neutral)``: actuator 1 contracts, actuator 2 extends with alpha.
EQ_5_1_SIGNS: tuple[int, int] = (-1, +1)

#: Neutral lengths (alpha = 0, taut unstretched cables). Not stated in the seed: the lengths at
#: which Table 5.1 gives x = 0 (L = 6.638 / 6.266 uH), converted with the Ch IV muscle's Eq 4.2.
SEED_NEUTRAL_LENGTHS_M: tuple[float, float] = (
    -14.68e6 * (89.417 / 13.47) * 1e-6 * 1e-3 + 0.333628,
    -14.68e6 * (86.979 / 13.881) * 1e-6 * 1e-3 + 0.333628,
)


@dataclass(frozen=True)
class RevoluteConfig:
    """Parameters of the revolute estimator (defaults: seed Tables 5.1, 5.2, r = 25.4 mm).

    Attributes:
        neutral_lengths_m: ``l_i_neutral`` of Eq 5.1 (m).
        calibrations: connection compliance ``1/k`` and stretch sign of each actuator (Eq 5.3).
        force_polynomials: Eq 5.5 per actuator.
        pulley_radius_m: ``r`` (m).
        compensate: remove the connection stretch (Eq 5.3); False gives ``alpha = x / r``.
    """

    neutral_lengths_m: tuple[float, float] = SEED_NEUTRAL_LENGTHS_M
    calibrations: tuple[ActuatorCalibration, ActuatorCalibration] = (ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION)
    force_polynomials: tuple[ForcePolynomial, ForcePolynomial] = (
        ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)
    pulley_radius_m: float = PULLEY_RADIUS_M
    compensate: bool = True

    def __post_init__(self) -> None:
        if not (len(self.neutral_lengths_m) == len(self.calibrations) == len(self.force_polynomials) == 2):
            raise EstimationConfigError("the revolute joint has exactly two actuators (Fig 5.4)")
        if not all(math.isfinite(v) and v > 0.0 for v in (*self.neutral_lengths_m, self.pulley_radius_m)):
            raise EstimationConfigError(
                f"neutral lengths {self.neutral_lengths_m} m and pulley radius {self.pulley_radius_m} m must be > 0")


class RevoluteEstimate(NamedTuple):
    """Per-actuator quantities (shape (2,)) and the fused angle.

    Attributes:
        actuator_angle_rad: angle implied by each actuator alone (NaN if its inputs are invalid).
        force_n: Eq 5.5 force (N, >= 0).
        stretch_m: connection stretch removed, ``sign_i F_i / k_i`` (m; 0 when not compensating).
        angle_rad: mean of the healthy actuators' angles (NaN if none).
        valid: True when ``angle_rad`` is finite.
    """

    actuator_angle_rad: FloatArray
    force_n: FloatArray
    stretch_m: FloatArray
    angle_rad: float
    valid: bool


def contraction_from_length_m(length_m: ArrayLike, neutral_lengths_m: ArrayLike) -> FloatArray:
    """Contractions ``x_i`` (m) of both actuators from their lengths (Eq 5.1)."""
    return np.asarray(EQ_5_1_SIGNS) * (np.asarray(length_m, dtype=float) - np.asarray(neutral_lengths_m))


def estimate_revolute(
    config: RevoluteConfig,
    length_m: ArrayLike,
    pressure_pa: ArrayLike,
    healthy: ArrayLike = (True, True),
) -> RevoluteEstimate:
    """Compliance-compensated joint angle from both muscle lengths and pressures (Eqs 5.1-5.5).

    Args:
        config: estimator parameters.
        length_m: lengths of actuators 1, 2 (m), shape (2,); NaN where invalid.
        pressure_pa: measured gauge pressures (Pa), shape (2,).
        healthy: actuators allowed into the fused angle (e.g. not flagged by fault detection).

    Real-time safe: invalid inputs give NaN entries, nothing raises on data.
    """
    lengths = np.asarray(length_m, dtype=float).reshape(2)
    pressures = np.asarray(pressure_pa, dtype=float).reshape(2)
    contraction = contraction_from_length_m(lengths, config.neutral_lengths_m)
    force = np.maximum([float(polynomial_force_n(poly, p, length))
                        for poly, p, length in zip(config.force_polynomials, pressures, lengths)], 0.0)
    used_force = force if config.compensate else np.zeros(2)
    angles = np.array([float(angle_from_contraction_rad(cal, x, f, config.pulley_radius_m))
                       for cal, x, f in zip(config.calibrations, contraction, used_force)])
    stretch = np.array([cal.stretch_sign * cal.compliance_m_per_n for cal in config.calibrations]) * used_force
    usable = np.isfinite(angles) & np.asarray(healthy, dtype=bool).reshape(2)
    fused = float(np.mean(angles[usable])) if np.any(usable) else math.nan
    return RevoluteEstimate(angles, force, stretch, fused, math.isfinite(fused))


class ScalarRevolute:
    """:func:`estimate_revolute`'s per-actuator quantities on Python floats (the per-scan path).

    The same operations in the same order as the vectorised functions (Eqs 5.1, 5.4, 5.5, 5.3),
    so the results are bitwise equal; the constants are taken from ``config`` once.
    """

    def __init__(self, config: RevoluteConfig) -> None:
        self._compensate = config.compensate
        self._radius_m = config.pulley_radius_m
        self._actuators = [
            (sign, float(neutral), poly.extended_length_m, poly.p00_n, poly.p01_n, poly.p02_n, poly.p10_n_per_pa,
             poly.p11_n_per_pa, cal.stretch_sign * cal.compliance_m_per_n)
            for sign, neutral, poly, cal in zip(EQ_5_1_SIGNS, config.neutral_lengths_m, config.force_polynomials,
                                                config.calibrations)]

    def actuators(self, length_m: list[float], pressure_pa: list[float]) -> tuple[list[float], list[float], list[float]]:
        """Per-actuator angle (rad), Eq 5.5 force (N, >= 0) and stretch removed (m), each of length 2.

        Args:
            length_m: lengths of actuators 1, 2 (m), NaN where invalid.
            pressure_pa: measured gauge pressures (Pa).
        """
        angles, forces, stretches = [], [], []
        for (sign, neutral, extended, p00, p01, p02, p10, p11, stretch_per_n), length, pressure in zip(
                self._actuators, length_m, pressure_pa):
            contraction = sign * (length - neutral)
            epsilon = (extended - length) / extended
            force = (p00 + (p01 + p02 * epsilon) * epsilon) + (p10 + p11 * epsilon) * pressure
            force = max(force, 0.0)  # NaN stays NaN, as np.maximum
            stretch = stretch_per_n * (force if self._compensate else 0.0)
            angles.append((contraction - stretch) / self._radius_m)
            forces.append(force)
            stretches.append(stretch)
        return angles, forces, stretches
