"""Calibration models of the seed and their least-squares fits.

Every calibration in the seed is a polynomial in one or two measured inputs, so one frozen
:class:`CalibrationModel` covers them all; :class:`ModelKind` names the term set:

- ``LINEAR``: ``y = a x + b``: length from inductance (Eq 4.2), contraction from inductance
  (Eq 5.2), angle from pressure difference (Eq 5.13), connection stretch from force (Eq 5.3,
  :func:`fit_connection_compliance`).
- ``LINEAR2``: ``y = a1 x1 + a2 x2 + b``: continuum tip angle from two inductances (Eq 5.11).
- ``POLY4``: single-variable 4th-order polynomial, e.g. ``v_a = f(L_1a)`` (§6.3.4, Table 6.3).
- ``POLY4_2D``: two-variable 4th-order polynomial (all 15 terms ``x1^i x2^j``, ``i + j <= 4``),
  e.g. ``v_a = f(L_1a, L_2a)`` (§6.4.1, Table 6.3).
- ``FORCE``: Eq 5.5, inputs ``(P, eps)``, terms ``[1, P, eps, P eps, eps^2]`` (coefficients
  ``p00, p10, p01, p11, p02``; :func:`force_polynomial_from_model`).

Coefficients are in the order of :func:`term_exponents`. The 4th-order polynomials are fitted and
evaluated in normalised inputs ``z = (x - offset) / scale`` (centre and half-width of the
calibrated range; inductances are ~1e-6 H, whose 4th powers would ruin the conditioning); the
linear kinds use raw SI inputs so that their coefficients read like the seed's tables.

Fits refuse (raise :class:`CalibrationFitError`) non-finite data, too few samples, a constant
input or target, and a rank-deficient design (e.g. two collinear inputs). Models serialise to
flat ROS parameter values (:meth:`CalibrationModel.to_parameters`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import CalibrationFitError, EstimationConfigError
from softinduct_ros.models.mckibben import ForcePolynomial
from softinduct_ros.paramfile import dump_parameters, nest_parameters, read_node_parameters

__all__ = [
    "CalibrationModel",
    "FitScore",
    "ModelKind",
    "ScalarModel",
    "design_matrix",
    "fit_connection_compliance",
    "fit_model",
    "force_polynomial_from_model",
    "read_ros_parameters",
    "score",
    "score_model",
    "term_exponents",
    "write_ros_parameters",
]

FloatArray = NDArray[np.float64]


class ModelKind(enum.Enum):
    """Term set of a calibration model (see the module docstring)."""

    LINEAR = "linear"
    LINEAR2 = "linear2"
    POLY4 = "poly4"
    POLY4_2D = "poly4_2d"
    FORCE = "force"


_EXPONENTS: dict[ModelKind, tuple[tuple[int, ...], ...]] = {
    ModelKind.LINEAR: ((1,), (0,)),
    ModelKind.LINEAR2: ((1, 0), (0, 1), (0, 0)),
    ModelKind.POLY4: tuple((i,) for i in range(5)),
    ModelKind.POLY4_2D: tuple((i, d - i) for d in range(5) for i in range(d, -1, -1)),
    ModelKind.FORCE: ((0, 0), (1, 0), (0, 1), (1, 1), (0, 2)),
}
_NORMALISED = frozenset({ModelKind.POLY4, ModelKind.POLY4_2D})


def term_exponents(kind: ModelKind) -> tuple[tuple[int, ...], ...]:
    """Exponents of the inputs in each term, in coefficient order (shape (n_terms, n_inputs))."""
    return _EXPONENTS[kind]


def _n_inputs(kind: ModelKind) -> int:
    return len(_EXPONENTS[kind][0])


def design_matrix(kind: ModelKind, z: ArrayLike) -> FloatArray:
    """Terms of ``kind`` at the (normalised) inputs ``z`` of shape (N, n_inputs): (N, n_terms)."""
    z_arr = np.asarray(z, dtype=float).reshape(-1, _n_inputs(kind))
    exponents = np.asarray(_EXPONENTS[kind])
    return np.prod(z_arr[:, None, :] ** exponents[None, :, :], axis=2)


class FitScore(NamedTuple):
    """Agreement of a model with data: R^2, RMS and largest absolute residual (target units)."""

    r_squared: float
    residual_rms: float
    max_abs_residual: float
    n_samples: int


@dataclass(frozen=True)
class CalibrationModel:
    """A fitted calibration ``target = sum_j c_j prod_i z_i^e_ji`` (see the module docstring).

    Attributes:
        kind: term set.
        coefficients: one per term, in :func:`term_exponents` order (target unit / input units).
        input_names: names of the inputs, e.g. ``("L_1a", "L_2a")``.
        target_name: name of the target, e.g. ``"v_a"``.
        input_units: SI unit of each input (``"H"``, ``"Pa"``, ``"1"``).
        target_unit: SI unit of the target (``"m"``, ``"rad"``, ``"N"``).
        input_min, input_max: calibrated range of each input (the fit data's extremes).
        input_offset, input_scale: normalisation ``z = (x - offset) / scale``.
        r_squared: coefficient of determination on the fit data.
        residual_rms: RMS of the fit residual (target unit).
        n_samples: number of samples fitted.
    """

    kind: ModelKind
    coefficients: tuple[float, ...]
    input_names: tuple[str, ...]
    target_name: str
    input_units: tuple[str, ...]
    target_unit: str
    input_min: tuple[float, ...]
    input_max: tuple[float, ...]
    input_offset: tuple[float, ...]
    input_scale: tuple[float, ...]
    r_squared: float = math.nan
    residual_rms: float = math.nan
    n_samples: int = 0

    def __post_init__(self) -> None:
        n = _n_inputs(self.kind)
        per_input = ("input_names", "input_units", "input_min", "input_max", "input_offset", "input_scale")
        for name in per_input:
            if len(getattr(self, name)) != n:
                raise EstimationConfigError(
                    f"{self.kind.value} model of {self.target_name}: {name} needs {n} value(s), "
                    f"got {len(getattr(self, name))}")
        if len(self.coefficients) != len(_EXPONENTS[self.kind]):
            raise EstimationConfigError(
                f"{self.kind.value} model of {self.target_name} needs {len(_EXPONENTS[self.kind])} "
                f"coefficients, got {len(self.coefficients)}; refit or fix the parameter file")
        values = self.coefficients + self.input_min + self.input_max + self.input_offset + self.input_scale
        if not all(math.isfinite(v) for v in values) or min(self.input_scale) <= 0.0:
            raise EstimationConfigError(
                f"model of {self.target_name}: coefficients, ranges and offsets must be finite and "
                f"scales > 0, got coefficients {self.coefficients}, scale {self.input_scale}")

    def _normalise(self, inputs: ArrayLike) -> FloatArray:
        x = np.asarray(inputs, dtype=float).reshape(-1, len(self.input_names))
        return (x - np.asarray(self.input_offset)) / np.asarray(self.input_scale)

    def evaluate(self, inputs: ArrayLike) -> FloatArray:
        """Target at ``inputs`` of shape (N, n_inputs) (or (N,) for one input): shape (N,).

        Real-time safe: non-finite inputs give NaN, nothing raises on data.
        """
        return design_matrix(self.kind, self._normalise(inputs)) @ np.asarray(self.coefficients)

    def in_range(self, inputs: ArrayLike, margin_fraction: float = 0.0) -> NDArray[np.bool_]:
        """True where every input lies in the calibrated range widened by ``margin_fraction``."""
        x = np.asarray(inputs, dtype=float).reshape(-1, len(self.input_names))
        low, high = np.asarray(self.input_min), np.asarray(self.input_max)
        margin = margin_fraction * (high - low)
        with np.errstate(invalid="ignore"):
            return np.all((x >= low - margin) & (x <= high + margin), axis=1)

    def to_parameters(self) -> dict[str, Any]:
        """Flat ROS parameter values (strings, lists of strings, lists of doubles)."""
        return {
            "kind": self.kind.value,
            "coefficients": [float(c) for c in self.coefficients],
            "input_names": list(self.input_names),
            "target_name": self.target_name,
            "input_units": list(self.input_units),
            "target_unit": self.target_unit,
            "input_min": [float(v) for v in self.input_min],
            "input_max": [float(v) for v in self.input_max],
            "input_offset": [float(v) for v in self.input_offset],
            "input_scale": [float(v) for v in self.input_scale],
            "r_squared": float(self.r_squared),
            "residual_rms": float(self.residual_rms),
            "n_samples": int(self.n_samples),
        }

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any]) -> CalibrationModel:
        """Inverse of :meth:`to_parameters`.

        Raises:
            EstimationConfigError: a key is missing or a value has the wrong size or kind.
        """
        try:
            kind = ModelKind(values["kind"])
            floats = {k: tuple(float(v) for v in values[k]) for k in
                      ("coefficients", "input_min", "input_max", "input_offset", "input_scale")}
            return cls(kind=kind, input_names=tuple(values["input_names"]),
                       target_name=str(values["target_name"]), input_units=tuple(values["input_units"]),
                       target_unit=str(values["target_unit"]), r_squared=float(values["r_squared"]),
                       residual_rms=float(values["residual_rms"]), n_samples=int(values["n_samples"]),
                       **floats)
        except KeyError as err:
            raise EstimationConfigError(
                f"calibration model parameters lack {err.args[0]!r}; write them with "
                "'softinduct calibrate'") from err
        except ValueError as err:
            if isinstance(err, EstimationConfigError):
                raise
            raise EstimationConfigError(f"invalid calibration model parameters: {err}") from err


class ScalarModel:
    """One sample of a :class:`CalibrationModel` on Python floats (the per-scan path).

    :meth:`CalibrationModel.evaluate` builds a design matrix and a dot product in numpy, whose
    per-call cost dwarfs the arithmetic of one sample. Here the coefficients are arranged once
    into a table ``c[i][j]`` of ``z_1^i z_2^j`` and evaluated by nested Horner
    ``sum_i z_1^i (sum_j c_ij z_2^j)``; the range bounds ``min - margin``, ``max + margin`` are
    precomputed with :meth:`CalibrationModel.in_range`'s operations, so :meth:`in_range` decides
    exactly as it does. The value differs from :meth:`CalibrationModel.evaluate` only by rounding
    (a few ulp of ``sum |c_j z^e_j|``: Horner and a BLAS dot sum in different orders).

    Args:
        model: the fitted model.
        margin_fraction: tolerance outside the calibrated range, as in :meth:`CalibrationModel.in_range`.
    """

    def __init__(self, model: CalibrationModel, margin_fraction: float = 0.0) -> None:
        pairs = [(e[0], e[1] if len(e) > 1 else 0) for e in _EXPONENTS[model.kind]]
        table = [[0.0] * (1 + max(j for i2, j in pairs if i2 == i)) for i in range(1 + max(i for i, _ in pairs))]
        for (i, j), coefficient in zip(pairs, model.coefficients):
            table[i][j] = float(coefficient)
        # Per power of z_1 (highest first): its highest-power coefficient of z_2, then the rest.
        self._rows = tuple((row[-1], tuple(row[-2::-1])) for row in reversed(table))
        offset, scale = model.input_offset, model.input_scale
        self._offset_1, self._scale_1, self._offset_2, self._scale_2 = offset[0], scale[0], offset[-1], scale[-1]
        self._bounds = [(low - margin_fraction * (high - low), high + margin_fraction * (high - low))
                        for low, high in zip(model.input_min, model.input_max)]

    def in_range(self, x: Sequence[float]) -> bool:
        """True where every input (model input order) lies in the widened range; NaN is outside."""
        for v, (low, high) in zip(x, self._bounds):
            if not low <= v <= high:
                return False
        return True

    def evaluate(self, x: Sequence[float]) -> float:
        """The target at one sample ``x`` (model input order, SI units); NaN in, NaN out."""
        z1 = (x[0] - self._offset_1) / self._scale_1
        z2 = (x[-1] - self._offset_2) / self._scale_2  # = z1 for a one-input model
        total = 0.0
        for inner, rest in self._rows:
            for c in rest:
                inner = inner * z2 + c
            total = total * z1 + inner
        return total


def _as_inputs(kind: ModelKind, inputs: ArrayLike, target: ArrayLike) -> tuple[FloatArray, FloatArray]:
    x = np.asarray(inputs, dtype=float)
    x = x.reshape(-1, 1) if x.ndim == 1 else x
    y = np.asarray(target, dtype=float).reshape(-1)
    if x.ndim != 2 or x.shape[1] != _n_inputs(kind) or x.shape[0] != y.shape[0]:
        raise CalibrationFitError(
            f"{kind.value} fit needs inputs of shape (N, {_n_inputs(kind)}) and a target of shape "
            f"(N,), got {x.shape} and {y.shape}")
    return x, y


def _check_fit_data(kind: ModelKind, x: FloatArray, y: FloatArray, names: Sequence[str]) -> None:
    n_terms = len(_EXPONENTS[kind])
    bad = ~(np.all(np.isfinite(x), axis=1) & np.isfinite(y))
    if np.any(bad):
        raise CalibrationFitError(
            f"{int(bad.sum())} of {y.size} samples are NaN or infinite (first at index "
            f"{int(np.argmax(bad))}); drop invalid samples before fitting")
    if y.size < n_terms + 1:
        raise CalibrationFitError(
            f"{kind.value} fit is under-determined: {y.size} samples for {n_terms} coefficients; "
            f"record at least {n_terms + 1} samples spanning the range")
    for column, name in enumerate(names):
        if np.ptp(x[:, column]) == 0.0:
            raise CalibrationFitError(
                f"input {name} is constant ({x[0, column]:g}) over all {y.size} samples; "
                "calibration data must sweep the actuator through its range")
    if np.ptp(y) == 0.0:
        raise CalibrationFitError(f"target is constant ({y[0]:g}); R^2 is undefined, sweep the joint")


def _normalisation(kind: ModelKind, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    if kind not in _NORMALISED:
        return np.zeros(x.shape[1]), np.ones(x.shape[1])
    low, high = x.min(axis=0), x.max(axis=0)
    return (low + high) / 2.0, (high - low) / 2.0


def _solve(kind: ModelKind, design: FloatArray, y: FloatArray) -> FloatArray:
    column_scale = np.max(np.abs(design), axis=0)
    column_scale[column_scale == 0.0] = 1.0
    solution, _, rank, _ = np.linalg.lstsq(design / column_scale, y, rcond=None)
    if rank < design.shape[1]:
        raise CalibrationFitError(
            f"{kind.value} fit is degenerate: design rank {rank} < {design.shape[1]} terms (inputs "
            "collinear or too few distinct values); use a simpler model or more varied data")
    return solution / column_scale


def score(predicted: ArrayLike, target: ArrayLike) -> FitScore:
    """R^2, RMS and max residual of ``predicted`` against ``target`` over their finite pairs."""
    p, t = np.asarray(predicted, dtype=float), np.asarray(target, dtype=float)
    keep = np.isfinite(p) & np.isfinite(t)
    if not np.any(keep):
        return FitScore(math.nan, math.nan, math.nan, 0)
    residual = t[keep] - p[keep]
    total = float(np.sum((t[keep] - np.mean(t[keep])) ** 2))
    r2 = 1.0 - float(np.sum(residual**2)) / total if total > 0.0 else math.nan
    return FitScore(r2, float(np.sqrt(np.mean(residual**2))), float(np.max(np.abs(residual))),
                    int(keep.sum()))


def score_model(model: CalibrationModel, inputs: ArrayLike, target: ArrayLike) -> FitScore:
    """:func:`score` of ``model`` on held-out data (e.g. the verification part)."""
    return score(model.evaluate(inputs), target)


def fit_model(
    kind: ModelKind,
    inputs: ArrayLike,
    target: ArrayLike,
    *,
    input_names: Sequence[str],
    target_name: str,
    input_units: Sequence[str],
    target_unit: str,
) -> CalibrationModel:
    """Least-squares fit of a calibration model.

    Args:
        kind: term set (see :class:`ModelKind`).
        inputs: measured inputs, shape (N, n_inputs) (or (N,) for one input), SI units.
        target: ground truth, shape (N,), SI units.
        input_names, target_name, input_units, target_unit: labels stored with the model.

    Returns:
        The model with its R^2, residual RMS and calibrated input range.

    Raises:
        CalibrationFitError: non-finite data, fewer than ``n_terms + 1`` samples, a constant
            input or target, or a rank-deficient design.
    """
    x, y = _as_inputs(kind, inputs, target)
    _check_fit_data(kind, x, y, input_names)
    offset, scale = _normalisation(kind, x)
    coefficients = _solve(kind, design_matrix(kind, (x - offset) / scale), y)
    fit_score = score(design_matrix(kind, (x - offset) / scale) @ coefficients, y)
    return CalibrationModel(
        kind=kind, coefficients=tuple(float(c) for c in coefficients),
        input_names=tuple(input_names), target_name=target_name, input_units=tuple(input_units),
        target_unit=target_unit, input_min=tuple(float(v) for v in x.min(axis=0)),
        input_max=tuple(float(v) for v in x.max(axis=0)), input_offset=tuple(float(v) for v in offset),
        input_scale=tuple(float(v) for v in scale), r_squared=fit_score.r_squared,
        residual_rms=fit_score.residual_rms, n_samples=int(y.size),
    )


def fit_connection_compliance(
    contraction_m: ArrayLike,
    angle_rad: ArrayLike,
    force_n: ArrayLike,
    stretch_sign: int,
    pulley_radius_m: float,
) -> CalibrationModel:
    """Fit the connection compliance ``1/k`` of Eq 5.3 from contraction, angle and tension.

    Eq 5.3 gives the stretch ``s (x - r alpha) = F / k`` (``s = +1`` for actuator 1, -1 for
    actuator 2); a LINEAR fit of the stretch on the force has slope ``1/k`` (m/N) and an
    intercept that absorbs a neutral-length error (ideally 0).

    Raises:
        CalibrationFitError: see :func:`fit_model`; also a ``stretch_sign`` other than +/-1.
    """
    if stretch_sign not in (-1, 1):
        raise CalibrationFitError(f"stretch_sign must be +1 or -1 (Eq 5.3), got {stretch_sign}")
    stretch = stretch_sign * (np.asarray(contraction_m, dtype=float)
                              - pulley_radius_m * np.asarray(angle_rad, dtype=float))
    return fit_model(ModelKind.LINEAR, force_n, stretch, input_names=("force",),
                     target_name="connection_stretch", input_units=("N",), target_unit="m")


def force_polynomial_from_model(model: CalibrationModel, extended_length_m: float) -> ForcePolynomial:
    """The Eq 5.5 :class:`ForcePolynomial` of a fitted ``FORCE`` model (inputs Pa and eps).

    Raises:
        EstimationConfigError: the model is not a ``FORCE`` model with inputs (Pa, 1).
    """
    if model.kind is not ModelKind.FORCE or model.input_units != ("Pa", "1"):
        raise EstimationConfigError(
            f"model of {model.target_name} is {model.kind.value} with inputs {model.input_units}; "
            "Eq 5.5 needs a force model of (pressure in Pa, contraction ratio)")
    p00, p10, p01, p11, p02 = model.coefficients
    return ForcePolynomial(p00, p10, p01, p11, p02, extended_length_m, model.r_squared)


def write_ros_parameters(path: Path | str, node_name: str, flat: Mapping[str, Any]) -> None:
    """Write ``{node_name: {ros__parameters: ...}}`` (a ``--params-file``) with nested groups."""
    text = dump_parameters({node_name: {"ros__parameters": nest_parameters(flat)}})
    Path(path).write_text(text, encoding="utf-8")


def read_ros_parameters(path: Path | str, node_name: str) -> dict[str, Any]:
    """Read the flat (dotted) parameters of ``node_name`` (its sections and ``/**``) from a params file.

    Raises:
        InputFileError, ConfigurationError: unreadable YAML, or not a parameter file.
        EstimationConfigError: no ``ros__parameters`` for the node.
    """
    values = read_node_parameters(path, node_name)
    if not values:
        raise EstimationConfigError(
            f"{path} has no '{node_name}: ros__parameters:' section; write it with 'softinduct calibrate'")
    return values