"""FREE kinematics: closed-form fiber-only model of Fiber-Reinforced Elastomeric Enclosures (Ch II).

A two-fiber-family FREE is described by the fiber-length ratio ``eta = b_beta / b_alpha``
(``0 < eta <= 1``, Eq 2.5), its size ``(b_beta, D0)`` and its state, the angle ``beta`` of the
shorter (beta) fiber family. ``b_beta`` is the unwound length of one beta fiber, ``D0`` the
diameter at ``beta = -pi/2`` (Eq 2.7), and ``n_0,beta = -b_beta / (pi D0)`` the beta-fiber turns
there. The alpha fibers are the longer, right-handed family (``alpha > 0``), so the domain is
``-alpha <= beta < alpha`` (Eq 2.4).

All functions take angles in radians and lengths in metres, broadcast over numpy arrays and
raise :class:`~softinduct_ros.models.errors.ModelError` for inputs outside the model's domain.

The McKibben muscle is the special case ``eta = 1``, ``alpha = -beta``: :func:`mckibben_braid_state`
gives its length, diameter and braid angle from the fiber length and turns (Eqs 2.1-2.2).
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

__all__ = [
    "BETA_LM_MIN_RAD",
    "BraidState",
    "FeasibleBetaRange",
    "FreeDesign",
    "FreeGeometry",
    "LimitingFamily",
    "alpha_rad",
    "axial_length_m",
    "design_from_spec",
    "diameter_m",
    "feasible_beta_range",
    "free_geometry",
    "locked_beta_rad",
    "locked_eta",
    "mckibben_braid_state",
    "mckibben_d0_m",
    "normalized_diameter",
    "normalized_surface_area",
    "rotation_turns",
    "surface_area_m2",
    "volume_derivative_m3_per_rad",
    "volume_m3",
]

FloatArray = NDArray[np.float64]

#: Most negative locked-manifold angle, reached by the McKibben muscle (eta = 1), Eq 2.17:
#: ``-2 atan(sqrt(2 - sqrt(3))) = -acos(1/sqrt(3)) ~ -54.7356 deg``.
BETA_LM_MIN_RAD: float = -2.0 * math.atan(math.sqrt(2.0 - math.sqrt(3.0)))

#: Grid used to bracket the roots of the rotation constraint (Eq 2.21) in :func:`design_from_spec`.
_DESIGN_SCAN_POINTS = 257


def _array(name: str, value: ArrayLike) -> FloatArray:
    """Return ``value`` as a float array, raising ModelError if any element is not finite."""
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ModelError(f"{name} must be finite, got {value!r}")
    return array


def _first_bad(array: FloatArray, bad: NDArray[np.bool_]) -> float:
    """Return the first element of ``array`` (broadcast to ``bad``) where ``bad`` holds."""
    return float(np.broadcast_to(array, bad.shape)[bad].flat[0])


def _positive(name: str, value: ArrayLike) -> FloatArray:
    """Return ``value`` as a float array, raising ModelError unless every element is > 0."""
    array = _array(name, value)
    if np.any(array <= 0.0):
        raise ModelError(f"{name} must be > 0, got {_first_bad(array, array <= 0.0):g}")
    return array


def _eta(value: ArrayLike) -> FloatArray:
    """Validate the fiber-length ratio eta = b_beta / b_alpha: 0 < eta <= 1 (Eq 2.5)."""
    eta = _array("eta", value)
    bad = (eta <= 0.0) | (eta > 1.0)
    if np.any(bad):
        raise ModelError(
            f"eta = {_first_bad(eta, bad):g} is outside 0 < eta <= 1 (Eq 2.5); eta is the ratio "
            "of the shorter (beta) to the longer (alpha) fiber length, so swap the families if > 1"
        )
    return eta


def _state(eta: ArrayLike, beta_rad: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Validate (eta, beta) against Eq 2.4: -pi/2 <= beta < alpha(beta) = acos(eta cos beta)."""
    eta_array = _eta(eta)
    beta = _array("beta_rad", beta_rad)
    below = beta < -math.pi / 2
    if np.any(below):
        raise ModelError(
            f"beta = {math.degrees(_first_bad(beta, below)):g} deg is below -90 deg (Eq 2.4)"
        )
    # beta < acos(eta cos beta) holds for every beta < 0; for beta >= 0 it needs eta < 1 and
    # beta < pi/2 (tested this way, not through acos, which rounds at eta = 1).
    not_below_alpha = (beta >= 0.0) & ((eta_array >= 1.0) | (beta >= math.pi / 2))
    if np.any(not_below_alpha):
        raise ModelError(
            f"beta = {math.degrees(_first_bad(beta, not_below_alpha)):g} deg is not below "
            "alpha = acos(eta cos beta) (Eq 2.4); for eta = 1 (McKibben) beta must be < 0, "
            "otherwise < 90 deg"
        )
    return eta_array, beta


def _gamma(eta: FloatArray, beta: FloatArray) -> FloatArray:
    """Return ``gamma = sqrt(1 - eta^2 cos^2 beta) = sin(alpha)`` (Eq 2.16)."""
    return np.sqrt(1.0 - (eta * np.cos(beta)) ** 2)


def alpha_rad(eta: ArrayLike, beta_rad: ArrayLike) -> FloatArray:
    """Angle of the alpha fibers, ``alpha = acos(eta cos beta)`` (Eq 2.6).

    Args:
        eta: fiber-length ratio b_beta / b_alpha, 0 < eta <= 1.
        beta_rad: beta fiber angle (rad), -pi/2 <= beta < alpha.

    Returns:
        alpha (rad), in (0, pi/2], broadcast shape of the inputs.
    """
    eta_array, beta = _state(eta, beta_rad)
    return np.arccos(eta_array * np.cos(beta))


def normalized_diameter(eta: ArrayLike, beta_rad: ArrayLike) -> FloatArray:
    """Diameter over D0, ``(gamma - eta sin beta) / (1 + eta)`` (Eqs 2.13, 2.28); in (0, 1]."""
    eta_array, beta = _state(eta, beta_rad)
    return (_gamma(eta_array, beta) - eta_array * np.sin(beta)) / (1.0 + eta_array)


def normalized_surface_area(eta: ArrayLike, beta_rad: ArrayLike) -> FloatArray:
    """Surface area over ``pi D0 b_beta``, ``cos(beta) D(beta) / D0`` (Eqs 2.19, 2.27)."""
    return np.cos(np.asarray(beta_rad, dtype=float)) * normalized_diameter(eta, beta_rad)


def axial_length_m(beta_rad: ArrayLike, b_beta_m: ArrayLike) -> FloatArray:
    """Axial length ``l = b_beta cos(beta)`` (m) (Eq 2.8)."""
    return _positive("b_beta_m", b_beta_m) * np.cos(_array("beta_rad", beta_rad))


def diameter_m(eta: ArrayLike, beta_rad: ArrayLike, d0_m: ArrayLike) -> FloatArray:
    """Cylinder diameter ``D = D0 (gamma - eta sin beta) / (1 + eta)`` (m) (Eq 2.13)."""
    return _positive("d0_m", d0_m) * normalized_diameter(eta, beta_rad)


def rotation_turns(
    eta: ArrayLike, beta_rad: ArrayLike, b_beta_m: ArrayLike, d0_m: ArrayLike
) -> FloatArray:
    """Axial rotation ``Delta n`` relative to the D0 state, in turns (Eqs 2.9, 2.12).

    ``Delta n = -n_0,beta (gamma + sin beta) / (gamma - eta sin beta)`` with
    ``n_0,beta = -b_beta / (pi D0)``. The seed's text says "in radians" but the quantity is a
    number of fiber turns (Eq 2.9 adds it to n); multiply by 2 pi for radians.
    """
    eta_array, beta = _state(eta, beta_rad)
    n0_beta = -_positive("b_beta_m", b_beta_m) / (math.pi * _positive("d0_m", d0_m))
    gamma = _gamma(eta_array, beta)
    return -n0_beta * (gamma + np.sin(beta)) / (gamma - eta_array * np.sin(beta))


def volume_m3(
    eta: ArrayLike, beta_rad: ArrayLike, b_beta_m: ArrayLike, d0_m: ArrayLike
) -> FloatArray:
    """Enclosed volume ``V = pi/4 D^2 l`` (m^3) (Eqs 2.14-2.15)."""
    diameter = diameter_m(eta, beta_rad, d0_m)
    return math.pi / 4.0 * diameter**2 * axial_length_m(beta_rad, b_beta_m)


def surface_area_m2(
    eta: ArrayLike, beta_rad: ArrayLike, b_beta_m: ArrayLike, d0_m: ArrayLike
) -> FloatArray:
    """Lateral surface area ``A_surf = pi D l`` (m^2) (Eq 2.19)."""
    return math.pi * diameter_m(eta, beta_rad, d0_m) * axial_length_m(beta_rad, b_beta_m)


def volume_derivative_m3_per_rad(
    eta: ArrayLike, beta_rad: ArrayLike, b_beta_m: ArrayLike, d0_m: ArrayLike
) -> FloatArray:
    """``dV/dbeta`` (m^3/rad) (Eq 2.16); zero on the locked manifold ``beta = beta_LM``."""
    eta_array, beta = _state(eta, beta_rad)
    scale = math.pi / 4.0 * _positive("d0_m", d0_m) ** 2 * _positive("b_beta_m", b_beta_m)
    gamma = _gamma(eta_array, beta)
    sin_beta = np.sin(beta)
    numerator = (gamma - eta_array * sin_beta) ** 2 * (
        sin_beta * gamma + 2.0 * eta_array * np.cos(beta) ** 2
    )
    return -scale * numerator / ((1.0 + eta_array) ** 2 * gamma)


class FreeGeometry(NamedTuple):
    """Kinematic state of a FREE (Eqs 2.6-2.19); every field is an array of the input shape."""

    alpha_rad: FloatArray
    length_m: FloatArray
    diameter_m: FloatArray
    rotation_turns: FloatArray
    volume_m3: FloatArray
    surface_area_m2: FloatArray
    volume_derivative_m3_per_rad: FloatArray


def free_geometry(
    eta: ArrayLike, beta_rad: ArrayLike, b_beta_m: ArrayLike, d0_m: ArrayLike
) -> FreeGeometry:
    """Evaluate every kinematic quantity of a FREE at state ``beta`` (Eqs 2.6-2.19)."""
    return FreeGeometry(
        alpha_rad=alpha_rad(eta, beta_rad),
        length_m=axial_length_m(beta_rad, b_beta_m),
        diameter_m=diameter_m(eta, beta_rad, d0_m),
        rotation_turns=rotation_turns(eta, beta_rad, b_beta_m, d0_m),
        volume_m3=volume_m3(eta, beta_rad, b_beta_m, d0_m),
        surface_area_m2=surface_area_m2(eta, beta_rad, b_beta_m, d0_m),
        volume_derivative_m3_per_rad=volume_derivative_m3_per_rad(eta, beta_rad, b_beta_m, d0_m),
    )


def locked_eta(beta_lm_rad: ArrayLike) -> FloatArray:
    """Fiber-length ratio whose volume is maximal at ``beta_lm`` (Eq 2.17).

    ``eta = 1 / (cos(beta_LM) sqrt(4 cot^2(beta_LM) + 1))`` for
    ``BETA_LM_MIN_RAD <= beta_LM < 0``.
    """
    beta = _array("beta_lm_rad", beta_lm_rad)
    bad = (beta < BETA_LM_MIN_RAD - 1e-12) | (beta >= 0.0)
    if np.any(bad):
        raise ModelError(
            f"beta_LM = {math.degrees(_first_bad(beta, bad)):g} deg is outside "
            f"[{math.degrees(BETA_LM_MIN_RAD):.4f}, 0) deg, the range of Eq 2.17"
        )
    eta = 1.0 / (np.cos(beta) * np.sqrt(4.0 / np.tan(beta) ** 2 + 1.0))
    return np.minimum(eta, 1.0)


def locked_beta_rad(eta: ArrayLike) -> FloatArray:
    """Angle ``beta_LM`` that maximises the volume for ``eta`` (inverse of Eq 2.17).

    Eq 2.17 squared is a quadratic in ``c = cos^2(beta_LM)``: ``3 eta^2 c^2 + (eta^2 + 1) c - 1
    = 0``; its positive root, written without cancellation, is
    ``c = 2 / ((eta^2 + 1) + sqrt((eta^2 + 1)^2 + 12 eta^2))``, and ``beta_LM < 0``.

    Returns:
        beta_LM (rad) in [BETA_LM_MIN_RAD, 0); -54.7356 deg for eta = 1.
    """
    eta_sq = _eta(eta) ** 2
    cos_sq = 2.0 / ((eta_sq + 1.0) + np.sqrt((eta_sq + 1.0) ** 2 + 12.0 * eta_sq))
    return -np.arccos(np.sqrt(cos_sq))


class LimitingFamily(enum.Enum):
    """Which fiber family's interference bounds the feasible range of beta (Eqs 2.26-2.27)."""

    ALPHA = "alpha"
    BETA = "beta"
    BOTH = "both"


class FeasibleBetaRange(NamedTuple):
    """Range of beta free of fiber interference (Eqs 2.27-2.29, Table 2.1)."""

    g_alpha: float
    g_beta: float
    beta_min_rad: float
    beta_max_rad: float
    limiting_family: LimitingFamily


def feasible_beta_range(
    eta: float, m_alpha: int, m_beta: int, d_fiber_m: float, d0_m: float
) -> FeasibleBetaRange:
    """Range of beta in which ``m_alpha`` and ``m_beta`` fibers of diameter ``d_fiber`` fit.

    ``G_alpha = m_alpha D_fiber / (eta pi D0)`` and ``G_beta = m_beta D_fiber / (pi D0)``
    (Eq 2.27) must stay below the normalised surface area ``cos(beta) D(beta) / D0`` (Eq 2.29).
    That function is zero at both ends of the domain and peaks at ``beta = -atan(eta)`` with
    value ``1 / (1 + eta)``, so each side holds exactly one boundary, found with Brent's method.

    Raises:
        InfeasibleDesignError: the larger G is not below ``1 / (1 + eta)``.
        ModelError: a count is < 1 or a size is not > 0.
    """
    eta_value = float(_eta(eta))
    for name, count in (("m_alpha", m_alpha), ("m_beta", m_beta)):
        if count < 1:
            raise ModelError(f"{name} must be >= 1 fiber, got {count}")
    width = float(_positive("d_fiber_m", d_fiber_m)) / (math.pi * float(_positive("d0_m", d0_m)))
    g_alpha, g_beta = m_alpha * width / eta_value, m_beta * width
    g_max, peak = max(g_alpha, g_beta), 1.0 / (1.0 + eta_value)
    if g_max >= peak:
        raise InfeasibleDesignError(
            f"max(G_alpha, G_beta) = {g_max:.4g} is not below 1/(1 + eta) = {peak:.4g}, the "
            "largest normalised surface area (Eq 2.29): use fewer or thinner fibers or a larger D0"
        )
    beta_peak = -math.atan(eta_value)
    beta_end = 0.0 if eta_value == 1.0 else math.pi / 2

    def margin(beta: float) -> float:
        # The domain's upper end (beta = alpha) is open; the area is 0 there, just below it too.
        return float(normalized_surface_area(eta_value, min(beta, beta_end - 1e-15))) - g_max

    family = (
        LimitingFamily.BOTH
        if math.isclose(g_alpha, g_beta, rel_tol=1e-9)
        else (LimitingFamily.ALPHA if g_alpha > g_beta else LimitingFamily.BETA)
    )
    return FeasibleBetaRange(
        g_alpha=g_alpha,
        g_beta=g_beta,
        beta_min_rad=brentq(margin, -math.pi / 2, beta_peak, xtol=1e-14),
        beta_max_rad=brentq(margin, beta_peak, beta_end, xtol=1e-14),
        limiting_family=family,
    )


class FreeDesign(NamedTuple):
    """FREE that meets a contraction-and-rotation spec (§2.3.1)."""

    eta: float
    b_beta_m: float
    d0_m: float
    beta1_rad: float
    beta2_rad: float
    beta_lm_rad: float
    d1_m: float


class _Spec(NamedTuple):
    l1_m: float
    l2_m: float
    turns: float
    d2_m: float
    lm_margin_rad: float


def _design_for_beta1(spec: _Spec, beta1_rad: float) -> FreeDesign:
    """Design that follows from a trial initial angle beta1 (Eqs 2.22-2.25, 2.13, 2.17)."""
    b_beta = spec.l1_m / math.cos(beta1_rad)
    beta2 = -math.acos(spec.l2_m / b_beta)
    beta_lm = beta2 - spec.lm_margin_rad
    eta = float(locked_eta(beta_lm))
    d0 = spec.d2_m / float(normalized_diameter(eta, beta2))
    d1 = d0 * float(normalized_diameter(eta, beta1_rad))
    return FreeDesign(eta, b_beta, d0, beta1_rad, beta2, beta_lm, d1)


def _rotation_residual(spec: _Spec, beta1_rad: float) -> float:
    """``n_1,beta - n_2,beta - turns`` (Eq 2.21) for a trial beta1."""
    design = _design_for_beta1(spec, beta1_rad)
    n1 = design.b_beta_m * math.sin(beta1_rad) / (design.d1_m * math.pi)
    n2 = design.b_beta_m * math.sin(design.beta2_rad) / (spec.d2_m * math.pi)
    return n1 - n2 - spec.turns


def _validated_spec(
    l1_m: float, l2_m: float, turns: float, d2_m: float, lm_margin_rad: float
) -> _Spec:
    """Check the §2.3.1 spec: 0 < l2 < l1, turns > 0, D2 > 0, 0 < margin < 54.7 deg."""
    for name, value in (("l1_m", l1_m), ("l2_m", l2_m), ("turns", turns), ("d2_m", d2_m)):
        _positive(name, value)
    if l2_m >= l1_m:
        raise ModelError(
            f"l2 = {l2_m:g} m must be shorter than l1 = {l1_m:g} m: the design of §2.3.1 "
            "is for a contracting FREE"
        )
    margin_deg = math.degrees(lm_margin_rad)
    if not 0.0 < lm_margin_rad < -BETA_LM_MIN_RAD:
        raise ModelError(
            f"lm margin = {margin_deg:g} deg must lie in (0, {-math.degrees(BETA_LM_MIN_RAD):.4f})"
            " deg so that beta2 stays reachable by pressurisation (Eq 2.20)"
        )
    return _Spec(float(l1_m), float(l2_m), float(turns), float(d2_m), float(lm_margin_rad))


def _beta1_lower_bound(spec: _Spec) -> float:
    """Most negative beta1 for which beta_LM = beta2 - margin stays >= BETA_LM_MIN_RAD (eta <= 1).

    Raises:
        InfeasibleDesignError: even beta1 -> 0 puts beta_LM below -54.7 deg.
    """
    cos_floor = spec.l1_m * math.cos(BETA_LM_MIN_RAD + spec.lm_margin_rad) / spec.l2_m
    if cos_floor >= 1.0:
        max_stroke = 1.0 - math.cos(BETA_LM_MIN_RAD + spec.lm_margin_rad)
        raise InfeasibleDesignError(
            f"a contraction from {spec.l1_m:g} m to {spec.l2_m:g} m "
            f"({1.0 - spec.l2_m / spec.l1_m:.1%}) exceeds the {max_stroke:.1%} that a "
            f"{math.degrees(spec.lm_margin_rad):g} deg margin to the locked manifold allows "
            "(Eqs 2.20, 2.23-2.24): reduce the stroke or the margin"
        )
    return -math.acos(cos_floor)


def design_from_spec(
    l1_m: float, l2_m: float, turns: float, d2_m: float, lm_margin_rad: float
) -> FreeDesign:
    """Solve the design case study of §2.3.1 (Eqs 2.20-2.25).

    Given the unpressurised length ``l1``, the contracted length ``l2``, the rotation
    ``n_1,beta - n_2,beta = turns`` between them, the contracted diameter ``D2`` and the margin
    ``beta2 - beta_LM``, find beta1 from Eq 2.21 and from it b_beta (2.22), beta2 (2.23),
    beta_LM (2.24), eta (2.17) and D0 (2.25). beta1 ranges over the angles for which eta <= 1
    (``beta_LM >= -54.7 deg``) up to 0; Eq 2.21 is bracketed on a grid there and solved with
    Brent's method; if it has several roots the one with the largest beta1 is returned.

    Raises:
        InfeasibleDesignError: no beta1 in that range gives the requested rotation.
        ModelError: the spec is malformed (lengths, margin).
    """
    spec = _validated_spec(l1_m, l2_m, turns, d2_m, lm_margin_rad)
    beta1_min = _beta1_lower_bound(spec)
    grid = np.linspace(0.0, beta1_min, _DESIGN_SCAN_POINTS)
    residuals = np.array([_rotation_residual(spec, b) for b in grid])
    crossings = np.flatnonzero(np.sign(residuals[:-1]) != np.sign(residuals[1:]))
    if crossings.size == 0:
        reach = spec.turns + residuals
        raise InfeasibleDesignError(
            f"a rotation of {spec.turns:g} turns is out of reach for l1 = {spec.l1_m:g} m, "
            f"l2 = {spec.l2_m:g} m and a {math.degrees(spec.lm_margin_rad):g} deg margin: "
            f"this spec allows {reach.min():.4g} to {reach.max():.4g} turns (Eq 2.21); "
            "change the rotation, the stroke or the margin"
        )
    first = int(crossings[0])
    beta1 = brentq(lambda b: _rotation_residual(spec, b), grid[first + 1], grid[first], xtol=1e-14)
    return _design_for_beta1(spec, beta1)


class BraidState(NamedTuple):
    """Geometry of a McKibben braid (eta = 1) at one length; arrays of the input shape."""

    length_m: FloatArray
    diameter_m: FloatArray
    braid_angle_rad: FloatArray


def mckibben_d0_m(fiber_length_m: ArrayLike, turns: ArrayLike) -> FloatArray:
    """Diameter of a braid when its fibers are circles, ``D0 = b / (n pi)`` (m) (Eq 2.7)."""
    return _positive("fiber_length_m", fiber_length_m) / (math.pi * _positive("turns", turns))


def mckibben_braid_state(
    fiber_length_m: ArrayLike, turns: ArrayLike, length_m: ArrayLike
) -> BraidState:
    """Braid angle and diameter of a McKibben braid (eta = 1, alpha = -beta) at ``length_m``.

    ``l = b cos(theta)`` and ``D = b sin(theta) / (n pi)`` (Eqs 2.1-2.2 with theta = alpha =
    -beta, the angle between fibers and axis); ``n`` is constant since a McKibben muscle does not
    rotate (Eq 2.11).

    Args:
        fiber_length_m: unwound length b of one fiber (m).
        turns: turns n of one fiber around the axis (> 0).
        length_m: axial length l (m), 0 < l <= b.

    Raises:
        ModelError: ``length_m`` is not in (0, fiber_length_m].
    """
    fiber = _positive("fiber_length_m", fiber_length_m)
    length = _positive("length_m", length_m)
    too_long = length > fiber
    if np.any(too_long):
        raise ModelError(
            f"length {_first_bad(length, too_long):g} m exceeds the fiber length "
            f"{_first_bad(fiber, too_long):g} m: an inextensible "
            "braid cannot be longer than its fibers (Eq 2.1)"
        )
    theta = np.arccos(length / fiber)
    diameter = mckibben_d0_m(fiber, turns) * np.sin(theta)
    return BraidState(np.broadcast_to(length, theta.shape).copy(), diameter, theta)
