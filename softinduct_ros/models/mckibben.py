"""McKibben muscle force: the seed's empirical polynomial (Eq 5.5), its inverse, the revolute
joint's length calibration and connection compliance (Eqs 5.2-5.3), and a physical force model
for the simulator (Chou-Hannaford / Tondu-Lopez with the braid kinematics of :mod:`free`).

Public API is SI (Pa, m, N, H). The seed's tables use MPa, mm and uH; the conversions are done
once, in the constants below.

Forces are tensions: a muscle cannot push. The physical model saturates at 0 N (Eq 5.8 applies
the same limit to the commanded forces). The empirical polynomial is returned as fitted (it can
be negative outside its calibration range, 0.1-0.31 MPa and 5-30 N); callers that need a tension
clip it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.models.errors import ModelError
from softinduct_ros.models.free import mckibben_braid_state, mckibben_d0_m

__all__ = [
    "ACTUATOR_1_CALIBRATION",
    "ACTUATOR_1_FORCE_POLYNOMIAL",
    "ACTUATOR_2_CALIBRATION",
    "ACTUATOR_2_FORCE_POLYNOMIAL",
    "PA_PER_MPA",
    "PULLEY_RADIUS_M",
    "SEED_ACTIVE_LENGTH_M",
    "SEED_BRAID_FIBER_LENGTH_M",
    "SEED_BRAID_LENGTH_M",
    "SEED_BRAID_TURNS",
    "SEED_MAX_PRESSURE_PA",
    "SEED_MUSCLE_GEOMETRY",
    "ActuatorCalibration",
    "ForcePolynomial",
    "McKibbenGeometry",
    "PressureSolution",
    "angle_from_contraction_rad",
    "contraction_for_angle_m",
    "contraction_from_inductance_m",
    "contraction_ratio",
    "physical_force_n",
    "polynomial_force_n",
    "pressure_for_force_checked_pa",
    "pressure_for_force_pa",
]

FloatArray = NDArray[np.float64]

PA_PER_MPA: float = 1e6
_M_PER_MM: float = 1e-3
_H_PER_UH: float = 1e-6

#: Highest actuator pressure of the revolute-joint experiments (gauge), §5.2.2.
SEED_MAX_PRESSURE_PA: float = 0.31 * PA_PER_MPA
#: Pulley radius r of the revolute joint, §5.2.
PULLEY_RADIUS_M: float = 25.4 * _M_PER_MM


def _array(name: str, value: ArrayLike) -> FloatArray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ModelError(f"{name} must be finite, got {value!r}")
    return array


def _require_positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ModelError(f"{name} must be a finite value > 0, got {value!r}")


def contraction_ratio(length_m: ArrayLike, extended_length_m: float) -> FloatArray:
    """Contraction ratio ``epsilon = (l_e - l) / l_e`` (Eq 5.4); dimensionless."""
    return (extended_length_m - np.asarray(length_m, dtype=float)) / extended_length_m


@dataclass(frozen=True)
class ForcePolynomial:
    """Empirical force model of Eq 5.5, in SI units.

    ``F = p00 + p10 P + p01 eps + p11 P eps + p02 eps^2`` with ``P`` the gauge pressure and
    ``eps = (l_e - l) / l_e`` the contraction ratio (Eq 5.4). The seed's Table 5.2 gives
    ``p10, p11`` in N/MPa; here they are N/Pa (use :meth:`from_seed_units`).

    Attributes:
        p00_n: constant term (N).
        p10_n_per_pa: pressure term (N/Pa).
        p01_n: contraction-ratio term (N).
        p11_n_per_pa: pressure x contraction-ratio term (N/Pa).
        p02_n: squared contraction-ratio term (N).
        extended_length_m: fully extended actuator length l_e of Eq 5.4 (m).
        r_squared: coefficient of determination of the seed's fit (for reference only).
    """

    p00_n: float
    p10_n_per_pa: float
    p01_n: float
    p11_n_per_pa: float
    p02_n: float
    extended_length_m: float
    r_squared: float = math.nan

    def __post_init__(self) -> None:
        for name in ("p00_n", "p10_n_per_pa", "p01_n", "p11_n_per_pa", "p02_n"):
            if not math.isfinite(getattr(self, name)):
                raise ModelError(
                    f"ForcePolynomial.{name} must be finite, got {getattr(self, name)}"
                )
        _require_positive("ForcePolynomial.extended_length_m", self.extended_length_m)

    @classmethod
    def from_seed_units(
        cls,
        p00_n: float,
        p10_n_per_mpa: float,
        p01_n: float,
        p11_n_per_mpa: float,
        p02_n: float,
        extended_length_m: float,
        r_squared: float = math.nan,
    ) -> ForcePolynomial:
        """Build from Table 5.2's units (pressure coefficients in N/MPa)."""
        return cls(
            p00_n,
            p10_n_per_mpa / PA_PER_MPA,
            p01_n,
            p11_n_per_mpa / PA_PER_MPA,
            p02_n,
            extended_length_m,
            r_squared,
        )

    def pressure_slope_n_per_pa(self, epsilon: ArrayLike) -> FloatArray:
        """``dF/dP = p10 + p11 eps`` (N/Pa): Eq 5.5 is linear in P."""
        return self.p10_n_per_pa + self.p11_n_per_pa * np.asarray(epsilon, dtype=float)

    def zero_pressure_force_n(self, epsilon: ArrayLike) -> FloatArray:
        """``F(P = 0) = p00 + p01 eps + p02 eps^2`` (N)."""
        eps = np.asarray(epsilon, dtype=float)
        return self.p00_n + (self.p01_n + self.p02_n * eps) * eps


#: Fully extended length l_e assumed for the Ch V muscles: the seed does not state it for the
#: revolute joint; its muscles follow Ch IV's process, whose active length is 29 cm (§4.2.1).
SEED_ACTIVE_LENGTH_M: float = 0.29

#: Table 5.2, actuator 1 (R^2 = 0.66).
ACTUATOR_1_FORCE_POLYNOMIAL = ForcePolynomial.from_seed_units(
    -24.312, 518.76, -33.769, -1429.5, -285.66, SEED_ACTIVE_LENGTH_M, 0.66
)
#: Table 5.2, actuator 2 (R^2 = 0.87).
ACTUATOR_2_FORCE_POLYNOMIAL = ForcePolynomial.from_seed_units(
    -37.934, 788.98, -200.03, -2503.7, 494.79, SEED_ACTIVE_LENGTH_M, 0.87
)


def polynomial_force_n(
    poly: ForcePolynomial, pressure_pa: ArrayLike, length_m: ArrayLike
) -> FloatArray:
    """Actuator force estimate ``F_hat`` of Eq 5.5 (N) at gauge pressure and length.

    Args:
        poly: identified coefficients (e.g. :data:`ACTUATOR_1_FORCE_POLYNOMIAL`).
        pressure_pa: gauge pressure (Pa), any shape.
        length_m: actuator length (m), broadcastable with ``pressure_pa``.

    Returns:
        Force (N), unclipped (see the module docstring).
    """
    epsilon = contraction_ratio(length_m, poly.extended_length_m)
    pressure = np.asarray(pressure_pa, dtype=float)
    return poly.zero_pressure_force_n(epsilon) + poly.pressure_slope_n_per_pa(epsilon) * pressure


class PressureSolution(NamedTuple):
    """Result of inverting Eq 5.5 for pressure.

    Attributes:
        pressure_pa: pressure (Pa) that gives the force, clipped to the allowed pressure range;
            NaN where no pressure at all gives it (``dF/dP <= 0`` at that contraction, or a
            non-finite input).
        reachable: True where the exact solution lies inside the allowed pressure range, so that
            ``polynomial_force_n(poly, pressure_pa, length_m)`` equals the requested force.
    """

    pressure_pa: FloatArray
    reachable: NDArray[np.bool_]


def _unclipped_pressure_pa(
    poly: ForcePolynomial, force: FloatArray, length: FloatArray
) -> FloatArray:
    """Exact solution of Eq 5.5 for P; NaN where ``dF/dP <= 0`` or inputs are not finite."""
    epsilon = contraction_ratio(length, poly.extended_length_m)
    slope = poly.pressure_slope_n_per_pa(epsilon)
    with np.errstate(divide="ignore", invalid="ignore"):
        pressure = (force - poly.zero_pressure_force_n(epsilon)) / slope
    return np.where(slope > 0.0, pressure, np.nan)


def pressure_for_force_pa(
    poly: ForcePolynomial,
    force_n: ArrayLike,
    length_m: ArrayLike,
    *,
    min_pressure_pa: float = 0.0,
    max_pressure_pa: float = SEED_MAX_PRESSURE_PA,
) -> PressureSolution:
    """Invert Eq 5.5: pressure that makes the actuator produce ``force_n`` at ``length_m``.

    Real-time safe: never raises on data; unreachable forces are flagged in ``reachable`` and
    their pressure saturated at the nearer range limit (see :class:`PressureSolution`). Eq 5.5 is
    linear in P, so the solution is closed-form: ``P = (F - F(0, eps)) / (p10 + p11 eps)``.

    Args:
        poly: identified coefficients.
        force_n: desired force (N), any shape.
        length_m: current actuator length (m), broadcastable with ``force_n``.
        min_pressure_pa: lowest allowed gauge pressure (Pa).
        max_pressure_pa: highest allowed gauge pressure (Pa); default 0.31 MPa (§5.2.2).
    """
    force = np.asarray(force_n, dtype=float)
    length = np.asarray(length_m, dtype=float)
    pressure = _unclipped_pressure_pa(poly, force, length)
    with np.errstate(invalid="ignore"):
        reachable = (pressure >= min_pressure_pa) & (pressure <= max_pressure_pa)
    return PressureSolution(np.clip(pressure, min_pressure_pa, max_pressure_pa), reachable)


def pressure_for_force_checked_pa(
    poly: ForcePolynomial,
    force_n: ArrayLike,
    length_m: ArrayLike,
    *,
    min_pressure_pa: float = 0.0,
    max_pressure_pa: float = SEED_MAX_PRESSURE_PA,
) -> FloatArray:
    """Like :func:`pressure_for_force_pa` but raise if any force is unreachable (not real-time).

    Raises:
        ModelError: names the first unreachable force, its length and the force range that
            ``[min_pressure_pa, max_pressure_pa]`` gives at that length.
    """
    force = _array("force_n", force_n)
    length = _array("length_m", length_m)
    solution = pressure_for_force_pa(
        poly, force, length, min_pressure_pa=min_pressure_pa, max_pressure_pa=max_pressure_pa
    )
    if np.all(solution.reachable):
        return solution.pressure_pa
    index = np.unravel_index(np.argmin(solution.reachable), solution.reachable.shape)
    bad_force = float(np.broadcast_to(force, solution.reachable.shape)[index])
    bad_length = float(np.broadcast_to(length, solution.reachable.shape)[index])
    limits = polynomial_force_n(poly, np.array([min_pressure_pa, max_pressure_pa]), bad_length)
    raise ModelError(
        f"force {bad_force:g} N is unreachable at length {bad_length:g} m: pressures "
        f"{min_pressure_pa:g}-{max_pressure_pa:g} Pa give {limits.min():.4g} to "
        f"{limits.max():.4g} N (Eq 5.5); lower the force or widen the pressure range"
    )


@dataclass(frozen=True)
class ActuatorCalibration:
    """One row of Table 5.1: length calibration (Eq 5.2) and connection compliance (Eq 5.3).

    Attributes:
        slope_m_per_h: ``a_r`` of Eq 5.2 (m/H; the seed gives mm/uH).
        offset_m: ``b_r`` of Eq 5.2 (m).
        compliance_m_per_n: ``1/k_hat`` of Eq 5.3 (m/N; the seed gives mm/N).
        stretch_sign: sign of the stretch term in Eq 5.3: +1 for actuator 1
            (``x1 = r alpha + F1/k1``), -1 for actuator 2 (``x2 = r alpha - F2/k2``).
        r_squared: coefficient of determination of the seed's Eq 5.2 fit (reference only).
    """

    slope_m_per_h: float
    offset_m: float
    compliance_m_per_n: float
    stretch_sign: int
    r_squared: float = math.nan

    def __post_init__(self) -> None:
        if not (math.isfinite(self.slope_m_per_h) and math.isfinite(self.offset_m)):
            raise ModelError(
                f"calibration slope/offset must be finite, got {self.slope_m_per_h}, "
                f"{self.offset_m}"
            )
        if not (math.isfinite(self.compliance_m_per_n) and self.compliance_m_per_n >= 0.0):
            raise ModelError(f"compliance_m_per_n must be >= 0, got {self.compliance_m_per_n}")
        if self.stretch_sign not in (-1, 1):
            raise ModelError(f"stretch_sign must be +1 or -1 (Eq 5.3), got {self.stretch_sign}")

    @property
    def stiffness_n_per_m(self) -> float:
        """Connection stiffness ``k_hat`` (N/m); inf for a rigid connection."""
        return math.inf if self.compliance_m_per_n == 0.0 else 1.0 / self.compliance_m_per_n


#: Table 5.1, actuator 1: a_r = 13.47 mm/uH, b_r = -89.417 mm, 1/k = 0.0547 mm/N.
ACTUATOR_1_CALIBRATION = ActuatorCalibration(
    13.47 * _M_PER_MM / _H_PER_UH, -89.417 * _M_PER_MM, 0.0547 * _M_PER_MM, +1, 0.99942
)
#: Table 5.1, actuator 2: a_r = -13.881 mm/uH, b_r = 86.979 mm, 1/k = 0.110 mm/N.
ACTUATOR_2_CALIBRATION = ActuatorCalibration(
    -13.881 * _M_PER_MM / _H_PER_UH, 86.979 * _M_PER_MM, 0.110 * _M_PER_MM, -1, 0.99910
)


def contraction_from_inductance_m(cal: ActuatorCalibration, inductance_h: ArrayLike) -> FloatArray:
    """Actuator contraction ``x = a_r L + b_r`` (m) from inductance (H) (Eq 5.2)."""
    return cal.slope_m_per_h * np.asarray(inductance_h, dtype=float) + cal.offset_m


def contraction_for_angle_m(
    cal: ActuatorCalibration,
    angle_rad: ArrayLike,
    force_n: ArrayLike,
    pulley_radius_m: float = PULLEY_RADIUS_M,
) -> FloatArray:
    """Contraction ``x = r alpha +/- F / k`` (m) at joint angle and cable tension (Eq 5.3)."""
    stretch = cal.stretch_sign * cal.compliance_m_per_n * np.asarray(force_n, dtype=float)
    return pulley_radius_m * np.asarray(angle_rad, dtype=float) + stretch


def angle_from_contraction_rad(
    cal: ActuatorCalibration,
    contraction_m: ArrayLike,
    force_n: ArrayLike,
    pulley_radius_m: float = PULLEY_RADIUS_M,
) -> FloatArray:
    """Joint angle ``alpha = (x -/+ F / k) / r`` (rad), Eq 5.3 solved for alpha."""
    stretch = cal.stretch_sign * cal.compliance_m_per_n * np.asarray(force_n, dtype=float)
    return (np.asarray(contraction_m, dtype=float) - stretch) / pulley_radius_m


@dataclass(frozen=True)
class McKibbenGeometry:
    """Braid of a McKibben muscle (eta = 1) for the physical force model.

    Attributes:
        fiber_length_m: unwound length b of one braid fiber over the active section (m).
        turns: turns n of one fiber around the axis over the active section.
        rest_length_m: unpressurised (fully extended) active length l0 (m), < fiber_length_m.
        end_effect_k: Tondu-Lopez end-effect factor k >= 1 (1 = ideal cylinder,
            Chou-Hannaford); larger values model the tapered ends losing force faster with
            contraction.
    """

    fiber_length_m: float
    turns: float
    rest_length_m: float
    end_effect_k: float = 1.0

    def __post_init__(self) -> None:
        for name in ("fiber_length_m", "turns", "rest_length_m"):
            _require_positive(f"McKibbenGeometry.{name}", getattr(self, name))
        if self.rest_length_m >= self.fiber_length_m:
            raise ModelError(
                f"McKibbenGeometry.rest_length_m = {self.rest_length_m} m must be shorter than "
                f"fiber_length_m = {self.fiber_length_m} m (l = b cos theta, Eq 2.1)"
            )
        if not (math.isfinite(self.end_effect_k) and self.end_effect_k >= 1.0):
            raise ModelError(f"McKibbenGeometry.end_effect_k must be >= 1, got {self.end_effect_k}")

    @property
    def d0_m(self) -> float:
        """Diameter at a 90 deg braid angle, ``D0 = b / (n pi)`` (m) (Eq 2.7)."""
        return float(mckibben_d0_m(self.fiber_length_m, self.turns))

    @property
    def rest_braid_angle_rad(self) -> float:
        """Braid angle at rest, ``theta0 = acos(l0 / b)`` (rad)."""
        return math.acos(self.rest_length_m / self.fiber_length_m)


#: Ch III-IV prototype braid: eta = 1, 8 fibers per family, b = 34 cm, n = 3.375 turns
#: (D0 = 3.2 cm), a 30 cm braid of which 29 cm is the active, fully extended muscle (§3.5, §4.2.1).
SEED_BRAID_FIBER_LENGTH_M: float = 0.34
SEED_BRAID_TURNS: float = 3.375
SEED_BRAID_LENGTH_M: float = 0.30

#: The seed's 29 cm muscle: the active 29/30 of the prototype braid (same D0 and rest braid
#: angle acos(30/34) = 28.1 deg), ideal cylinder (k = 1).
SEED_MUSCLE_GEOMETRY = McKibbenGeometry(
    fiber_length_m=SEED_BRAID_FIBER_LENGTH_M * SEED_ACTIVE_LENGTH_M / SEED_BRAID_LENGTH_M,
    turns=SEED_BRAID_TURNS * SEED_ACTIVE_LENGTH_M / SEED_BRAID_LENGTH_M,
    rest_length_m=SEED_ACTIVE_LENGTH_M,
)


def physical_force_n(
    pressure_pa: ArrayLike, length_m: ArrayLike, geometry: McKibbenGeometry
) -> FloatArray:
    """Tension of a McKibben muscle from braid kinematics (Chou-Hannaford / Tondu-Lopez).

    ``F = (pi D0^2 P / 4) (3 cos^2(theta_k) - 1)``, clipped at 0 N, with ``D0 = b / (n pi)``
    (Eq 2.7) and ``cos(theta_k) = (1 - k eps) cos(theta0)``, ``eps = (l0 - l) / l0``.
    For k = 1, ``cos(theta_k) = l / b``, the braid angle of :func:`free.mckibben_braid_state`
    (Chou and Hannaford 1996); k > 1 is Tondu and Lopez's (2000) end-effect correction, with
    ``cos(theta_k)`` clipped to [0, 1].
    The force vanishes on the locked manifold (theta = 54.7 deg, Eq 2.17 with eta = 1), at
    ``P <= 0`` (a muscle cannot push) and beyond; it rises with pressure and with length.

    Args:
        pressure_pa: gauge pressure (Pa), any shape.
        length_m: active length (m), broadcastable; 0 < l <= fiber_length_m.
        geometry: braid parameters.

    Returns:
        Tension (N) >= 0, broadcast shape of the inputs.

    Raises:
        ModelError: a length is outside (0, fiber_length_m] (the inextensible braid's limit).
    """
    pressure = _array("pressure_pa", pressure_pa)
    state = mckibben_braid_state(geometry.fiber_length_m, geometry.turns, length_m)
    epsilon = contraction_ratio(state.length_m, geometry.rest_length_m)
    cos_theta = (1.0 - geometry.end_effect_k * epsilon) * math.cos(geometry.rest_braid_angle_rad)
    shape_factor = np.maximum(3.0 * np.clip(cos_theta, 0.0, 1.0) ** 2 - 1.0, 0.0)
    area = math.pi / 4.0 * geometry.d0_m**2
    return area * np.maximum(pressure, 0.0) * shape_factor
