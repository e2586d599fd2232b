"""Bellows joint orientation and lateral offset from the four half-bellows circuits (Ch VI §6.4).

Calibration (§6.4.1, Table 6.3): each half's bending components are 4th-order polynomials of
that half's two circuits, ``v_a = f(L_1a, L_2a)``, ``u_a = f(L_2a, L_1a)``,
``v_b = f(L_3b, L_4b)``, ``u_b = f(L_4b, L_3b)`` (two-sensor, RMSE 1.11 deg in the seed), or of
one circuit each, ``v_a = f(L_1a)`` ... (single-sensor, 1.76 deg). Bellows 1 and 3 change length
with ``v``, 2 and 4 with ``u`` (Eq 6.3).

Composition (Eq 6.2): the tip pose is ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)`` (proximal half ``b`` at
the base). The tip orientation is reported as its rotation vector ``(u, v)`` (Eq 6.1) and the
lateral offset as the tip's ``(x, y)`` position: for the level, laterally displaced joint of
§6.4.2 this is the displacement ``x`` that the seed measured (14 mm, estimated within 1.3 mm).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.fits import CalibrationModel, ModelKind, fit_model
from softinduct_ros.models.bellows import SEED_JOINT, section_transform

__all__ = [
    "BELLOWS_TARGETS",
    "BellowsCalibration",
    "BellowsEstimate",
    "compose_halves",
    "estimate_bellows",
    "fit_bellows_calibration",
    "orientation_error_rad",
    "sensor_inputs",
]

#: Calibrated components, in the order of the parameter file and of :class:`BellowsEstimate`.
BELLOWS_TARGETS: tuple[str, ...] = ("u_a", "v_a", "u_b", "v_b")
_CHANNELS = {"u_a": ("L_2a", "L_1a"), "v_a": ("L_1a", "L_2a"), "u_b": ("L_4b", "L_3b"), "v_b": ("L_3b", "L_4b")}


def sensor_inputs(target: str, sensors: int) -> tuple[str, ...]:
    """Channel names a component is fitted on (Table 6.3): the primary one first.

    Raises:
        EstimationConfigError: an unknown target, or ``sensors`` not 1 or 2.
    """
    if target not in _CHANNELS or sensors not in (1, 2):
        raise EstimationConfigError(
            f"bellows component {target!r} with {sensors} sensor(s): targets are {BELLOWS_TARGETS}, "
            "sensors 1 or 2")
    return _CHANNELS[target][:sensors]


@dataclass(frozen=True)
class BellowsCalibration:
    """The four component models and the cable length.

    Attributes:
        models: target name (``u_a, v_a, u_b, v_b``) -> fitted model.
        cable_length_m: cable length ``h`` between the plates (m); each half is ``h/2``.
        range_margin_fraction: tolerance outside the calibrated inductance ranges.
    """

    models: Mapping[str, CalibrationModel]
    cable_length_m: float = SEED_JOINT.cable_length_m
    range_margin_fraction: float = 0.05

    def __post_init__(self) -> None:
        missing = [t for t in BELLOWS_TARGETS if t not in self.models]
        if missing:
            raise EstimationConfigError(f"bellows calibration lacks models for {missing}; fit all four")
        if not (math.isfinite(self.cable_length_m) and self.cable_length_m > 0.0):
            raise EstimationConfigError(f"cable_length_m must be > 0, got {self.cable_length_m}")

    def to_parameters(self) -> dict[str, Any]:
        """Flat parameters: ``models.<target>.<field>`` plus the cable length."""
        flat: dict[str, Any] = {"cable_length_m": float(self.cable_length_m),
                                "range_margin_fraction": float(self.range_margin_fraction)}
        for target in BELLOWS_TARGETS:
            flat.update({f"models.{target}.{k}": v for k, v in self.models[target].to_parameters().items()})
        return flat

    @classmethod
    def from_parameters(cls, flat: Mapping[str, Any]) -> BellowsCalibration:
        """Inverse of :meth:`to_parameters`."""
        models = {t: CalibrationModel.from_parameters(
            {k.split(".", 2)[2]: v for k, v in flat.items() if k.startswith(f"models.{t}.")})
            for t in BELLOWS_TARGETS}
        return cls(models, float(flat.get("cable_length_m", SEED_JOINT.cable_length_m)),
                   float(flat.get("range_margin_fraction", 0.05)))


class BellowsEstimate(NamedTuple):
    """Half bending components, tip rotation vector (rad), lateral offset (m), validity."""

    u_a: float
    v_a: float
    u_b: float
    v_b: float
    tip_u: float
    tip_v: float
    lateral_offset_x_m: float
    lateral_offset_y_m: float
    valid: bool
    invalid_components: tuple[str, ...]


def compose_halves(u_a: float, v_a: float, u_b: float, v_b: float, cable_length_m: float) -> np.ndarray:
    """Tip pose ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)`` (Eq 6.2), shape (4, 4)."""
    half = cable_length_m / 2.0
    return section_transform(u_b, v_b, half) @ section_transform(u_a, v_a, half)


def _component(model: CalibrationModel, inductance: Mapping[str, float], margin: float) -> float:
    x = np.array([[inductance.get(name, math.nan) for name in model.input_names]])
    value = float(model.evaluate(x)[0])
    return value if bool(model.in_range(x, margin)[0]) and math.isfinite(value) else math.nan


def estimate_bellows(
    calibration: BellowsCalibration, channel_names: Sequence[str], inductance_h: Sequence[float]
) -> BellowsEstimate:
    """Half components from one scan, composed to tip orientation and lateral offset (Eq 6.2).

    A component whose inputs are missing, non-finite or outside the calibrated range is NaN and
    makes the composed quantities NaN (and ``valid`` False). Real-time safe.
    """
    by_name = dict(zip(channel_names, (float(v) for v in inductance_h)))
    parts = {t: _component(calibration.models[t], by_name, calibration.range_margin_fraction)
             for t in BELLOWS_TARGETS}
    bad = tuple(t for t in BELLOWS_TARGETS if not math.isfinite(parts[t]))
    if bad:
        return BellowsEstimate(*parts.values(), math.nan, math.nan, math.nan, math.nan, False, bad)
    pose = compose_halves(parts["u_a"], parts["v_a"], parts["u_b"], parts["v_b"], calibration.cable_length_m)
    rotvec = Rotation.from_matrix(pose[:3, :3]).as_rotvec()
    return BellowsEstimate(*parts.values(), float(rotvec[0]), float(rotvec[1]),
                           float(pose[0, 3]), float(pose[1, 3]), True, ())


def fit_bellows_calibration(
    inductance_h: Mapping[str, ArrayLike],
    components_rad: Mapping[str, ArrayLike],
    sensors: int = 2,
    cable_length_m: float = SEED_JOINT.cable_length_m,
) -> BellowsCalibration:
    """Fit the four 4th-order component models of Table 6.3 (§6.4.1).

    Args:
        inductance_h: channel name (``L_1a, L_2a, L_3b, L_4b``) -> inductances (H), shape (N,).
        components_rad: ``u_a, v_a, u_b, v_b`` -> ground truth (rad), shape (N,); the seed used
            ``u_a = u_b = u_hat / 2`` from the IMU.
        sensors: 2 for ``v_a = f(L_1a, L_2a)`` ..., 1 for ``v_a = f(L_1a)`` ...
        cable_length_m: ``h`` (m).

    Raises:
        CalibrationFitError: see :func:`~softinduct_ros.estimation.fits.fit_model`.
        EstimationConfigError: a channel or component is missing.
    """
    kind = ModelKind.POLY4_2D if sensors == 2 else ModelKind.POLY4
    models = {}
    for target in BELLOWS_TARGETS:
        names = sensor_inputs(target, sensors)
        missing = [n for n in (*names, target) if n not in inductance_h and n not in components_rad]
        if missing:
            raise EstimationConfigError(f"bellows calibration data lacks {missing}")
        x = np.column_stack([np.asarray(inductance_h[n], dtype=float) for n in names])
        models[target] = fit_model(kind, x, components_rad[target], input_names=names, target_name=target,
                                   input_units=("H",) * len(names), target_unit="rad")
    return BellowsCalibration(models, cable_length_m)


def orientation_error_rad(halves: ArrayLike, true_halves: ArrayLike, cable_length_m: float) -> np.ndarray:
    """Angle between estimated and true tip axes, Table 6.3's error measure (§6.4.1).

    Args:
        halves, true_halves: ``(u_a, v_a, u_b, v_b)`` per sample, shape (N, 4) (rad).
        cable_length_m: ``h`` (m).

    Returns:
        Angles (rad), shape (N,): ``acos`` of the inner product of the two tip z-axes.
    """
    est, true = (np.asarray(a, dtype=float).reshape(-1, 4) for a in (halves, true_halves))
    half = cable_length_m / 2.0

    def tip_axis(q: np.ndarray) -> np.ndarray:
        pose = section_transform(q[:, 2], q[:, 3], half) @ section_transform(q[:, 0], q[:, 1], half)
        return pose[:, :3, 2]

    dots = np.sum(tip_axis(est) * tip_axis(true), axis=1)
    return np.arccos(np.clip(dots, -1.0, 1.0))
