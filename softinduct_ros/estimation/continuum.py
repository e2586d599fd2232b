"""Continuum manipulator tip angle (Ch V §5.3): from lengths (Eq 5.10) or inductances (Eq 5.11).

- Eq 5.10, constant curvature around a spine of fixed length ``s``:
  ``alpha = 2 (s - l1) / D1 = 2 (l2 - s) / D2``; each actuator gives one estimate, the fused
  angle is the mean of the healthy ones.
- Eq 5.11, the seed's empirical calibration ``alpha = a_c1 L1 + a_c2 L2 + b_c`` (a ``LINEAR2``
  :class:`~softinduct_ros.estimation.fits.CalibrationModel`; Table 5.5 in :data:`SEED_EQ_5_11`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.fits import CalibrationModel, ModelKind

__all__ = [
    "SEED_EQ_5_11",
    "ContinuumEstimate",
    "SpineGeometry",
    "angle_from_inductances",
    "angle_from_lengths",
]

FloatArray = NDArray[np.float64]
_RAD_PER_DEG_PER_UH = math.radians(1.0) / 1e-6

#: Table 5.5: a_c1 = 31.93 deg/uH, a_c2 = -45.11 deg/uH, b_c = 77.08 deg (R^2 = 0.999, residual
#: RMS 1.17 deg). The seed gives no calibrated range; 2.9-6.9 uH (the Ch IV muscle's) is assumed.
SEED_EQ_5_11 = CalibrationModel(
    kind=ModelKind.LINEAR2,
    coefficients=(31.93 * _RAD_PER_DEG_PER_UH, -45.11 * _RAD_PER_DEG_PER_UH, math.radians(77.08)),
    input_names=("muscle_1", "muscle_2"), target_name="alpha", input_units=("H", "H"), target_unit="rad",
    input_min=(2.9e-6, 2.9e-6), input_max=(6.9e-6, 6.9e-6), input_offset=(0.0, 0.0), input_scale=(1.0, 1.0),
    r_squared=0.999, residual_rms=math.radians(1.17),
)


@dataclass(frozen=True)
class SpineGeometry:
    """Eq 5.10 geometry (not given numerically in the seed; defaults: a 29 cm muscle).

    Attributes:
        spine_length_m: length ``s`` of the flexible spine (m).
        diameters_m: ``D1, D2``: twice the distance of each actuator's centre line from the spine (m).
    """

    spine_length_m: float = 0.29
    diameters_m: tuple[float, float] = (0.02, 0.02)

    def __post_init__(self) -> None:
        values = (self.spine_length_m, *self.diameters_m)
        if len(self.diameters_m) != 2 or not all(math.isfinite(v) and v > 0.0 for v in values):
            raise EstimationConfigError(
                f"spine length {self.spine_length_m} m and two diameters {self.diameters_m} m must be > 0")


class ContinuumEstimate(NamedTuple):
    """Per-actuator angles (rad, shape (2,); NaN for Eq 5.11), fused angle and validity."""

    actuator_angle_rad: FloatArray
    angle_rad: float
    valid: bool


def angle_from_lengths(geometry: SpineGeometry, length_m: ArrayLike, healthy: ArrayLike = (True, True)) -> ContinuumEstimate:
    """Eq 5.10 from both actuator lengths (m, shape (2,), NaN where invalid)."""
    lengths = np.asarray(length_m, dtype=float).reshape(2)
    s = geometry.spine_length_m
    angles = 2.0 * np.array([s - lengths[0], lengths[1] - s]) / np.asarray(geometry.diameters_m)
    usable = np.isfinite(angles) & np.asarray(healthy, dtype=bool).reshape(2)
    fused = float(np.mean(angles[usable])) if np.any(usable) else math.nan
    return ContinuumEstimate(angles, fused, math.isfinite(fused))


def angle_from_inductances(
    model: CalibrationModel, inductance_h: ArrayLike, margin_fraction: float = 0.02
) -> ContinuumEstimate:
    """Eq 5.11 from both inductances (H, shape (2,)); invalid outside the calibrated range."""
    inductance = np.asarray(inductance_h, dtype=float).reshape(1, 2)
    angle = float(model.evaluate(inductance)[0])
    valid = bool(model.in_range(inductance, margin_fraction)[0]) and math.isfinite(angle)
    return ContinuumEstimate(np.full(2, np.nan), angle if valid else math.nan, valid)
