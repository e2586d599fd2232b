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

Two paths give the same estimate: :func:`estimate_bellows` (numpy design matrices, the 4x4
poses of :func:`compose_halves` and scipy's ``Rotation``; the reference) and, per scan,
:class:`BellowsEstimator` (Python floats: precomputed polynomial tables and the closed-form
composition :func:`tip_from_halves`), which decides validity identically and agrees to rounding
(~1e-16 rad, m) at a small fraction of the cost.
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
from softinduct_ros.estimation.fits import CalibrationModel, ModelKind, ScalarModel, fit_model
from softinduct_ros.models.bellows import SEED_JOINT, section_transform

__all__ = [
    "BELLOWS_TARGETS",
    "BellowsCalibration",
    "BellowsEstimate",
    "BellowsEstimator",
    "compose_halves",
    "estimate_bellows",
    "fit_bellows_calibration",
    "orientation_error_rad",
    "sensor_inputs",
    "tip_from_halves",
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


def _half_rotation(u: float, v: float) -> tuple[float, float, float, float]:
    """Half angle cosine, ``sin(theta/2) / theta``, ``zeta`` and ``gamma`` of one half (Eq 6.2)."""
    theta = math.hypot(u, v)
    half_sin = math.sin(0.5 * theta)
    k = half_sin / theta if theta > 0.0 else 0.5
    half_cos = math.cos(0.5 * theta)
    return half_cos, k, 2.0 * k * half_cos, -2.0 * k * k  # zeta = sin(theta)/theta, gamma = (cos - 1)/theta^2


def tip_from_halves(u_a: float, v_a: float, u_b: float, v_b: float, half_m: float) -> tuple[float, float, float, float]:
    """Tip rotation vector ``(u, v)`` (rad) and position ``(x, y)`` (m) of Eq 6.2 on Python floats.

    The closed form of ``compose_halves`` followed by the rotation vector of its rotation (Eq 6.1):
    each half turns by ``theta = |(u, v)|`` about ``(u, v, 0) / theta``, so the tip quaternion is
    ``q_b q_a`` with ``q = (cos(theta/2), sin(theta/2) (u, v, 0) / theta)`` and the tip position is
    ``R_b p_a + p_b``, with ``p = h/2 (-gamma v, gamma u, zeta)`` and ``R_b``'s rows as in
    :func:`~softinduct_ros.models.bellows.section_transform`. Agrees with ``compose_halves`` and
    scipy's ``Rotation.as_rotvec`` to rounding (the rotation angle is taken in [0, pi]).

    Args:
        u_a, v_a: distal half's components (rad).
        u_b, v_b: proximal half's components (rad).
        half_m: arc length of one half, ``h / 2`` (m).
    """
    wa, ka, zeta_a, gamma_a = _half_rotation(u_a, v_a)
    wb, kb, zeta_b, gamma_b = _half_rotation(u_b, v_b)
    xa, ya, xb, yb = ka * u_a, ka * v_a, kb * u_b, kb * v_b
    w, qx, qy, qz = wb * wa - (xb * xa + yb * ya), wb * xa + wa * xb, wb * ya + wa * yb, xb * ya - yb * xa
    if w < 0.0:  # the same rotation with the angle in [0, pi], as scipy
        w, qx, qy, qz = -w, -qx, -qy, -qz
    norm = math.sqrt(qx * qx + qy * qy + qz * qz)
    scale = 2.0 * math.atan2(norm, w) / norm if norm > 0.0 else 2.0  # angle / sin(angle / 2)
    pa = (-gamma_a * half_m * v_a, gamma_a * half_m * u_a, zeta_a * half_m)
    x = (gamma_b * v_b * v_b + 1.0) * pa[0] - gamma_b * u_b * v_b * pa[1] + zeta_b * v_b * pa[2] - gamma_b * half_m * v_b
    y = -gamma_b * u_b * v_b * pa[0] + (gamma_b * u_b * u_b + 1.0) * pa[1] - zeta_b * u_b * pa[2] + gamma_b * half_m * u_b
    return scale * qx, scale * qy, x, y


class BellowsEstimator:
    """:func:`estimate_bellows` for a fixed channel order on Python floats (the per-scan path).

    The four component models become :class:`~softinduct_ros.estimation.fits.ScalarModel` tables
    and the composition is :func:`tip_from_halves`, once per scan instead of numpy design
    matrices and scipy's ``Rotation``. Validity decisions (missing, non-finite, outside the
    widened range) are exactly :func:`estimate_bellows`'s; the values agree to rounding.

    Args:
        calibration: the four fitted components and the cable length.
        channel_names: names of the inductances passed to :meth:`estimate`, in order.
    """

    def __init__(self, calibration: BellowsCalibration, channel_names: Sequence[str]) -> None:
        self._names = tuple(channel_names)
        self._half_m = calibration.cable_length_m / 2.0
        margin = calibration.range_margin_fraction
        self._models = [(t, calibration.models[t], ScalarModel(calibration.models[t], margin)) for t in BELLOWS_TARGETS]
        self._components = self._indexed(len(self._names))

    def _indexed(self, count: int) -> list[tuple[str, ScalarModel, list[int]]]:
        """Per component: target, model, input positions among the first ``count`` names (-1: absent)."""
        index = {name: i for i, name in enumerate(self._names[:count])}  # the last duplicate wins, as dict(zip())
        return [(t, scalar, [index.get(n, -1) for n in model.input_names]) for t, model, scalar in self._models]

    def estimate(self, inductance_h: Sequence[float]) -> BellowsEstimate:
        """Half components and tip pose from one scan (H, in ``channel_names`` order, NaN if invalid).

        A shorter or longer sequence is matched to the first names as :func:`estimate_bellows` does.
        """
        components = self._components if len(inductance_h) == len(self._names) else self._indexed(len(inductance_h))
        parts, bad = [], []
        for target, scalar, positions in components:
            x = [float(inductance_h[i]) if i >= 0 else math.nan for i in positions]
            value = scalar.evaluate(x) if scalar.in_range(x) else math.nan
            if not math.isfinite(value):
                value = math.nan
                bad.append(target)
            parts.append(value)
        if bad:
            return BellowsEstimate(*parts, math.nan, math.nan, math.nan, math.nan, False, tuple(bad))
        return BellowsEstimate(*parts, *tip_from_halves(*parts, self._half_m), True, ())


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
