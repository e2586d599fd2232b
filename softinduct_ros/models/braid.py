"""Smart Braid sensors: inductance, resistance and Q of a braid of conductive fibers (Ch III-IV).

The seed's normalised model (Eqs 3.2-3.3) rests on a function ``chi(eta, beta)`` that it
tabulated with FastHenry2 but did not print. Here the inductance is computed directly from the
fiber geometry with the filament method of :mod:`softinduct_ros.models.filaments`, and
``chi`` follows from it (Eq 3.2 inverted).

Geometry (Ch II, Eqs 2.1-2.13, via :mod:`softinduct_ros.models.free`): ``m`` fibers per family,
the beta family of unwound length ``b_beta`` and ``n_0`` turns at ``D0 = b_beta / (pi n_0)``
(Eq 2.7), the alpha family ``b_alpha = b_beta / eta``. At state ``beta`` every fiber is a helix
of axial length ``l = b_beta cos(beta)`` on the cylinder of diameter ``D(beta)`` (Eq 2.13),
with ``n = b sin(angle) / (pi D)`` turns (Eq 2.2). As in the seed's simulations (§3.4.1) the
``k``-th alpha and beta fibers start at the same azimuth ``2 pi k / m`` at the base.

Crossing distance. Where an alpha and a beta fiber cross, the mutual kernel between the two
families is ``1 / sqrt(r^2 + c^2)`` (``contact_m`` of
:func:`~softinduct_ros.models.filaments.filament_paths`): ``c`` is the distance between the
two wire axes at a crossing. Each alpha-beta pair crosses ``2 n`` times, ``2 m^2 n`` crossings
in all (about 420 for the seed's muscle), where the opposite axial currents of the two
families and their same-sense azimuthal currents are closest. The larger ``c``, the less the
axial currents cancel there; that dominates where the fibers run axially, so ``c`` raises ``L``
of an extended muscle much more than of a contracted one and flattens ``dL/dl``. For the
seed's Ch IV muscle (:data:`softinduct_ros.sim.muscle.SEED_SENSOR_BRAID`) ``c = D_fiber`` gives
3.53 / 6.90 uH at 290 / 232.5 mm (5.9e-8 H/mm) and ``c = 0`` 3.05 / 6.88 uH (6.7e-8 H/mm),
against the measured 2.96 / 6.88 uH (6.81e-8 H/mm, Eq 4.2). Three layouts (:class:`BraidLayout`):

- ``WOVEN`` (default, for design): both families on the diameter ``D`` and ``c = D_fiber``, one
  insulated fiber diameter, as where the wires of a real braid cross over each other.
- ``COINCIDENT``: both families on ``D`` and ``c = 0``, the crossing wires not separated: the
  seed's FastHenry2 convention (§3.4.1, "The diameter D_alpha of the alpha-family fibers was
  equal to that of the beta fibers D_beta"; Table 3.1's header; §3.4.3: the normalised model
  "allows us to ignore the braiding or layering of the conductors"). The bare centre-line
  kernel of two crossing lines has an integrable ``1 / r`` singularity: the closed-form inner
  integral is finite and the near-field Gauss-Legendre rule integrates its logarithmic peak
  with an error ~ 1 / order (about 3 % of one crossing pair at the default order 16, within
  0.2 % for the whole braid; ``test_braid.py`` checks a crossing against the exact formula for
  filaments meeting at a point and a small braid against a separate Neumann sum).
- ``LAYERED``, the "layered fibers" of Table 3.1: ``D_alpha = D + D_fiber`` and
  ``D_beta = D - D_fiber``, so the families never touch and ``c = 0``.

Circuit (§3.3): the current flows up (base to top) every alpha fiber and down every beta fiber,
so both families circle the axis the same way (a solenoid, Fig. 4.1) while their axial
currents oppose. Series: all ``2m`` fibers carry the same current. Parallel: the alpha fibers
form one parallel group, the beta fibers another, the groups in series; the split is solved
from the inductance matrix (:func:`~softinduct_ros.models.filaments.network_inductance`) and,
by the ``m``-fold symmetry, equals the seed's ``1/m`` split. The short end connections between
fibers (zero length where fiber ends meet, as in the seed's prototype with 3.375 turns) and the
lead wires are not modelled.

Every fiber of a family is the rotation of the first by ``2 pi k / m``, so the ``2m x 2m``
fiber inductance matrix is block-circulant: only the rows of one alpha and one beta fiber are
computed, which makes a table of ~100 lengths take a few seconds.

All lengths in m, angles in rad, inductances in H, resistances in Ohm, frequencies in Hz.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from softinduct_ros.models import free
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError
from softinduct_ros.models.filaments import (
    DEFAULT_QUADRATURE,
    MU0_H_PER_M,
    UNIFORM_CURRENT_Y,
    Quadrature,
    branch_inductance_rows,
    filament_paths,
    internal_inductance_h,
    network_inductance,
)

__all__ = [
    "COPPER_RESISTIVITY_OHM_M",
    "DEFAULT_EXCITATION_FREQUENCY_HZ",
    "DEFAULT_SEGMENTS_PER_TURN",
    "BraidDesign",
    "BraidGeometry",
    "BraidLayout",
    "BraidState",
    "Wiring",
    "beta_for_length",
    "braid_branch_matrix",
    "braid_design",
    "braid_inductance",
    "braid_inductance_table",
    "braid_resistance_ohm",
    "braid_state",
    "chi",
    "fiber_paths",
    "normalized_quality_factor",
    "quality_factor",
    "resonant_frequency_hz",
    "sensitivity_h_per_m",
    "skin_depth_m",
    "solenoid_inductance_h",
    "wire_impedance_factors",
]

FloatArray = NDArray[np.float64]

COPPER_RESISTIVITY_OHM_M: float = 1.0 / 5.8e7
"""Annealed copper, conductivity 5.8e7 S/m as in the seed (§3.4.1)."""

DEFAULT_SEGMENTS_PER_TURN: int = 16
"""Straight segments per fiber turn: within 0.1 % of 64 per turn for the seed's prototype (see
``test_braid.py``; the seed's FastHenry2 model used 50 nodes per turn)."""

DEFAULT_EXCITATION_FREQUENCY_HZ: float = 30e3
"""Effective excitation frequency of the seed's LCR meter (NI PXI-4072, §3.4.4)."""

_MIN_SEGMENTS_PER_FIBER = 5
"""The seed used five nodes for fibers of less than a tenth of a turn (§3.4.1)."""

_SENSITIVITY_STEP_FRACTION = 2e-3
"""Central-difference step of dL/dl, as a fraction of the beta-fiber length."""

_SELF_CONSISTENCY_ITERATIONS = 4
"""Fixed-point iterations of resonant frequency and internal inductance (converges in ~2)."""


class Wiring(enum.Enum):
    """How the fibers are connected (§3.3)."""

    SERIES = "series"
    PARALLEL = "parallel"


class BraidLayout(enum.Enum):
    """Radial arrangement of the two fiber families and their crossing distance (module docstring)."""

    WOVEN = "woven"
    """Both families on ``D``, crossing wire axes one fiber diameter apart (a real braid)."""
    COINCIDENT = "coincident"
    """Both families on ``D``, crossing wires not separated: the seed's FastHenry2 model (§3.4.1)."""
    LAYERED = "layered"
    """Alpha family on ``D + D_fiber``, beta family on ``D - D_fiber`` (Table 3.1)."""


@dataclass(frozen=True)
class BraidGeometry:
    """A Smart Braid FREE: fiber families, conductor and wiring (§3.3-3.5).

    Attributes:
        eta: fiber-length ratio ``b_beta / b_alpha``, 0 < eta <= 1 (Eq 2.5); 1 for McKibben.
        b_beta_m: unwound length of one beta fiber (m).
        turns_0: turns of a beta fiber at ``D0`` (``|n_0,beta|``, Eq 2.7), > 0.
        fibers_per_family: ``m``, fibers in each family (>= 1).
        wire_radius_m: conductor radius ``a`` (m).
        wiring: series or parallel (§3.3).
        fiber_diameter_m: outer diameter of a fiber incl. insulation (m): bounds the fiber fit
            (Eqs 2.26-2.29), the crossing distance of the woven layout and the radial offset of
            the layered one. Default ``3 a`` (the seed's ``D_fiber = 1.5`` conductor diameters).
        layout: woven, coincident (the seed's simulations) or layered (Table 3.1); sets the
            crossing distance (:attr:`crossing_distance_m`, module docstring).
        conductor_area_m2: conductor cross-section for the resistance (m^2); default ``pi a^2``.
        resistivity_ohm_m: conductor resistivity (Ohm m).
        segments_per_turn: discretisation of the helices.
        quadrature: Gauss-Legendre orders of the filament method.
    """

    eta: float
    b_beta_m: float
    turns_0: float
    fibers_per_family: int
    wire_radius_m: float
    wiring: Wiring = Wiring.SERIES
    fiber_diameter_m: float | None = None
    layout: BraidLayout = BraidLayout.WOVEN
    conductor_area_m2: float | None = None
    resistivity_ohm_m: float = COPPER_RESISTIVITY_OHM_M
    segments_per_turn: int = DEFAULT_SEGMENTS_PER_TURN
    quadrature: Quadrature = DEFAULT_QUADRATURE

    def __post_init__(self) -> None:
        if not 0.0 < self.eta <= 1.0:
            raise ModelError(f"eta = {self.eta:g} is outside 0 < eta <= 1 (Eq 2.5)")
        for name in ("b_beta_m", "turns_0", "wire_radius_m", "resistivity_ohm_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ModelError(f"{name} must be finite and > 0, got {value!r}")
        if self.fibers_per_family < 1:
            raise ModelError(f"fibers_per_family must be >= 1, got {self.fibers_per_family}")
        if self.segments_per_turn < 3:
            raise ModelError(f"segments_per_turn must be >= 3, got {self.segments_per_turn}")
        if self.fiber_diameter < 2.0 * self.wire_radius_m:
            raise ModelError(
                f"fiber_diameter_m = {self.fiber_diameter:g} m is less than the conductor "
                f"diameter {2.0 * self.wire_radius_m:g} m: give the insulated outer diameter"
            )
        if self.conductor_area_m2 is not None and not self.conductor_area_m2 > 0.0:
            raise ModelError(f"conductor_area_m2 must be > 0, got {self.conductor_area_m2!r}")

    @property
    def fiber_diameter(self) -> float:
        """Fiber outer diameter ``D_fiber`` (m), the default ``3 a`` applied."""
        return 3.0 * self.wire_radius_m if self.fiber_diameter_m is None else self.fiber_diameter_m

    @property
    def crossing_distance_m(self) -> float:
        """Axis distance ``c`` (m) of crossing alpha and beta wires: ``D_fiber`` woven, else 0."""
        return self.fiber_diameter if self.layout is BraidLayout.WOVEN else 0.0

    @property
    def conductor_area(self) -> float:
        """Conductor cross-section ``A_cond`` (m^2), the default ``pi a^2`` applied."""
        if self.conductor_area_m2 is None:
            return math.pi * self.wire_radius_m**2
        return self.conductor_area_m2

    @property
    def d0_m(self) -> float:
        """``D0 = b_beta / (pi n_0)`` (m) (Eq 2.7)."""
        return self.b_beta_m / (math.pi * self.turns_0)

    @property
    def b_alpha_m(self) -> float:
        """Unwound alpha-fiber length ``b_beta / eta`` (m) (Eq 2.5)."""
        return self.b_beta_m / self.eta


class BraidState(NamedTuple):
    """Kinematic state of the braid at one ``beta`` (Eqs 2.1-2.13)."""

    beta_rad: float
    alpha_rad: float
    length_m: float
    diameter_m: float
    turns_alpha: float
    turns_beta: float


def braid_state(geometry: BraidGeometry, beta_rad: float) -> BraidState:
    """Length, diameter and signed fiber turns at ``beta`` (Eqs 2.2, 2.6, 2.8, 2.13).

    Raises:
        ModelError: ``beta`` is outside the FREE domain (Eq 2.4) or gives zero length.
        InfeasibleDesignError: the fibers do not fit side by side (Eqs 2.26-2.27).
    """
    alpha = float(free.alpha_rad(geometry.eta, beta_rad))
    length = float(free.axial_length_m(beta_rad, geometry.b_beta_m))
    if not length > 0.0:
        raise ModelError(f"beta = {math.degrees(beta_rad):g} deg gives zero length (Eq 2.8)")
    diameter = float(free.diameter_m(geometry.eta, beta_rad, geometry.d0_m))
    _check_fiber_fit(geometry, beta_rad, diameter)
    turns_beta = geometry.b_beta_m * math.sin(beta_rad) / (math.pi * diameter)
    turns_alpha = geometry.b_alpha_m * math.sin(alpha) / (math.pi * diameter)
    return BraidState(beta_rad, alpha, length, diameter, turns_alpha, turns_beta)


def _check_fiber_fit(geometry: BraidGeometry, beta: float, diameter: float) -> None:
    """The fibers fit side by side (Eqs 2.26-2.29, via :func:`free.feasible_beta_range`)."""
    m = geometry.fibers_per_family
    feasible = free.feasible_beta_range(geometry.eta, m, m, geometry.fiber_diameter, geometry.d0_m)
    if not feasible.beta_min_rad < beta < feasible.beta_max_rad or diameter <= geometry.fiber_diameter:
        raise InfeasibleDesignError(
            f"at beta = {math.degrees(beta):.4g} deg the {m} fibers of {geometry.fiber_diameter:g} m "
            f"per family do not fit on D = {diameter:.4g} m; the feasible range is "
            f"{math.degrees(feasible.beta_min_rad):.4g}..{math.degrees(feasible.beta_max_rad):.4g} "
            "deg (Eqs 2.26-2.29): use fewer or thinner fibers or a state inside that range"
        )


def beta_for_length(geometry: BraidGeometry, length_m: ArrayLike, beta_sign: float = -1.0) -> FloatArray:
    """State angle ``beta = sign * acos(l / b_beta)`` for axial lengths ``l`` (Eq 2.8 inverted).

    Args:
        geometry: the braid.
        length_m: axial lengths, 0 < l <= b_beta (m).
        beta_sign: sign of beta; -1 for McKibben muscles and the seed's prototype.

    Raises:
        ModelError: a length is outside (0, b_beta].
    """
    length = np.asarray(length_m, dtype=float)
    bad = ~((length > 0.0) & (length <= geometry.b_beta_m))
    if np.any(bad):
        raise ModelError(
            f"length {length[bad].flat[0]:g} m is outside (0, b_beta = {geometry.b_beta_m:g}] m: "
            "inextensible fibers bound the length (Eq 2.8)"
        )
    return math.copysign(1.0, beta_sign) * np.arccos(length / geometry.b_beta_m)


def _helix(
    diameter: float, turns: float, length: float, start_angle: float, segments_per_turn: int
) -> FloatArray:
    """Polyline of a helix from z = 0 to z = l, ``(K + 1, 3)``.

    The nodes sit on the radius ``r sqrt(dphi / sin dphi)`` so that each polygonal turn encloses
    the helix's cross-section ``pi r^2``; an inscribed polygon would lose ``dphi^2 / 6`` of the
    area (and of the solenoid flux), 0.6 % at 32 segments per turn.
    """
    count = max(_MIN_SEGMENTS_PER_FIBER, math.ceil(abs(turns) * segments_per_turn))
    fraction = np.linspace(0.0, 1.0, count + 1)
    angle = start_angle + 2.0 * math.pi * turns * fraction
    step = 2.0 * math.pi * abs(turns) / count
    radius = 0.5 * diameter * math.sqrt(step / math.sin(step))
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), length * fraction])


def fiber_paths(geometry: BraidGeometry, beta_rad: float) -> list[FloatArray]:
    """Polylines of the ``2 m`` fibers in the direction of the current.

    Returns:
        Alpha fibers ``0..m-1`` (base to top) then beta fibers ``0..m-1`` (top to base), on the
        diameter ``D`` (woven, coincident) or ``D + D_fiber`` and ``D - D_fiber`` (layered); fiber ``k``
        starts at azimuth ``2 pi k / m``.
    """
    state = braid_state(geometry, beta_rad)
    m, spt = geometry.fibers_per_family, geometry.segments_per_turn
    starts = 2.0 * math.pi * np.arange(m) / m
    offset = geometry.fiber_diameter if geometry.layout is BraidLayout.LAYERED else 0.0
    outer, inner = state.diameter_m + offset, state.diameter_m - offset
    alpha = [_helix(outer, state.turns_alpha, state.length_m, s, spt) for s in starts]
    beta = [_helix(inner, state.turns_beta, state.length_m, s, spt)[::-1] for s in starts]
    return alpha + beta


def _circulant(rows: FloatArray, m: int) -> FloatArray:
    """Fiber matrix ``(2m, 2m)`` from the rows of fibers alpha_0 and beta_0 (rotation symmetry)."""
    shift = (np.arange(m)[None, :] - np.arange(m)[:, None]) % m
    alpha_row, beta_row = rows
    top = np.hstack([alpha_row[shift], alpha_row[m + shift]])
    bottom = np.hstack([beta_row[shift], beta_row[m + shift]])
    matrix = np.vstack([top, bottom])
    return 0.5 * (matrix + matrix.T)


def _contact_matrix(geometry: BraidGeometry) -> FloatArray:
    """Crossing distance between alpha and beta wires, 0 within a family ``(2m, 2m)`` (m)."""
    family = np.repeat([0, 1], geometry.fibers_per_family)
    crossing = family[:, None] != family[None, :]
    return np.where(crossing, geometry.crossing_distance_m, 0.0)


def _external_matrix(geometry: BraidGeometry, beta_rad: float) -> tuple[FloatArray, FloatArray]:
    """Fiber matrix without internal inductance ``(2m, 2m)``, and each fiber's ``mu0 l / 4 pi``."""
    paths = fiber_paths(geometry, beta_rad)
    m = geometry.fibers_per_family
    segments = filament_paths(paths, geometry.wire_radius_m, _contact_matrix(geometry))
    rows = branch_inductance_rows(
        segments, [0, m], current_distribution=0.0, quadrature=geometry.quadrature
    )
    wire_lengths = np.array([np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)) for p in paths])
    return _circulant(rows, m), internal_inductance_h(wire_lengths, 1.0)


def braid_branch_matrix(
    geometry: BraidGeometry, beta_rad: float, current_distribution: float = UNIFORM_CURRENT_Y
) -> FloatArray:
    """Fiber inductance matrix ``(2m, 2m)`` (H) at state ``beta``, alpha fibers first.

    Args:
        geometry: the braid.
        beta_rad: state angle (rad).
        current_distribution: ``Y`` of Eq 3.1 (0.5 uniform current; see
            :func:`wire_impedance_factors` for its frequency dependence).
    """
    external, internal_per_y = _external_matrix(geometry, beta_rad)
    return external + np.diag(current_distribution * internal_per_y)


def _groups(geometry: BraidGeometry) -> list[list[int]]:
    m = geometry.fibers_per_family
    if geometry.wiring is Wiring.SERIES:
        return [[k] for k in range(2 * m)]
    return [list(range(m)), list(range(m, 2 * m))]


def braid_inductance(
    geometry: BraidGeometry, beta_rad: float, current_distribution: float = UNIFORM_CURRENT_Y
) -> float:
    """Inductance (H) of the Smart Braid circuit at state ``beta`` (numerical Eqs 3.2-3.3)."""
    matrix = braid_branch_matrix(geometry, beta_rad, current_distribution)
    return network_inductance(matrix, _groups(geometry))


def braid_inductance_table(
    geometry: BraidGeometry,
    lengths_m: ArrayLike,
    *,
    beta_sign: float = -1.0,
    current_distribution: float = UNIFORM_CURRENT_Y,
) -> FloatArray:
    """Inductance (H) at each axial length (m), for a simulator to interpolate; shape of input."""
    betas = beta_for_length(geometry, lengths_m, beta_sign)
    values = [braid_inductance(geometry, float(b), current_distribution) for b in betas.flat]
    return np.asarray(values).reshape(betas.shape)


def sensitivity_h_per_m(
    geometry: BraidGeometry,
    beta_rad: float,
    current_distribution: float = UNIFORM_CURRENT_Y,
) -> float:
    """``dL/dl`` (H/m) at state ``beta``, by a central difference in length.

    Negative for a McKibben muscle: the inductance rises as it contracts (Ch IV).
    """
    length = float(free.axial_length_m(beta_rad, geometry.b_beta_m))
    step = _SENSITIVITY_STEP_FRACTION * geometry.b_beta_m
    upper = min(length + step, geometry.b_beta_m)
    lengths = np.array([length - step, upper])
    values = braid_inductance_table(
        geometry, lengths, beta_sign=math.copysign(1.0, beta_rad),
        current_distribution=current_distribution,
    )
    return float((values[1] - values[0]) / (lengths[1] - lengths[0]))


def solenoid_inductance_h(geometry: BraidGeometry, beta_rad: float) -> float:
    """Long-solenoid approximation ``mu N^2 A / l`` (Eq 4.1).

    ``N = m (|n_alpha| + |n_beta|)`` turns in series (the families circle the axis the same
    way), ``A = pi D^2 / 4``; divided by ``m^2`` for the parallel wiring (Eq 3.3).
    """
    state = braid_state(geometry, beta_rad)
    m = geometry.fibers_per_family
    turns = m * (abs(state.turns_alpha) + abs(state.turns_beta))
    area = math.pi * state.diameter_m**2 / 4.0
    inductance = MU0_H_PER_M * turns**2 * area / state.length_m
    return inductance if geometry.wiring is Wiring.SERIES else inductance / m**2


def chi(geometry: BraidGeometry, inductance_h: float) -> float:
    """Normalised inductance ``chi = L pi / (mu m^2 b_alpha)`` (Eq 3.2; Eq 3.3 for parallel)."""
    m = geometry.fibers_per_family
    scale = m**2 if geometry.wiring is Wiring.SERIES else 1.0
    return inductance_h * math.pi / (MU0_H_PER_M * scale * geometry.b_alpha_m)


def skin_depth_m(
    frequency_hz: float, resistivity_ohm_m: float, mu_cond_h_per_m: float = MU0_H_PER_M
) -> float:
    """Skin depth ``delta = sqrt(2 rho / (2 pi f mu_cond))`` (m) (Eq 3.6); inf at DC."""
    if frequency_hz < 0.0:
        raise ModelError(f"frequency must be >= 0 Hz, got {frequency_hz:g}")
    if frequency_hz == 0.0:
        return math.inf
    return math.sqrt(2.0 * resistivity_ohm_m / (2.0 * math.pi * frequency_hz * mu_cond_h_per_m))


def wire_impedance_factors(
    wire_radius_m: float, frequency_hz: float, resistivity_ohm_m: float
) -> tuple[float, float]:
    """AC resistance ratio and internal-inductance factor ``Y`` of a round wire.

    From the exact internal impedance of an isolated round conductor,
    ``Z / R_dc = (k a / 2) J0(k a) / J1(k a)`` with ``k = (1 - j) / delta``:
    ``R_ac / R_dc = Re(Z / R_dc)``, which tends to Eq 3.6's ``a / (2 delta)`` (plus 1/4) for
    ``delta << a`` and to 1 at DC; and ``Y = 2 delta^2 Im(Z / R_dc) / a^2``, the ``Y`` of
    Eq 3.1 (0.5 at DC, ``delta / a -> 0`` at high frequency). Proximity effect neglected.

    Returns:
        ``(R_ac / R_dc, Y)``.
    """
    delta = skin_depth_m(frequency_hz, resistivity_ohm_m)
    if math.isinf(delta):
        return 1.0, UNIFORM_CURRENT_Y
    ka = (1.0 - 1.0j) * wire_radius_m / delta
    ratio = 0.5 * ka * special.jve(0, ka) / special.jve(1, ka)
    return float(ratio.real), float(2.0 * delta**2 * ratio.imag / wire_radius_m**2)


def braid_resistance_ohm(geometry: BraidGeometry, frequency_hz: float = 0.0) -> float:
    """Circuit resistance (Ohm): Eq 3.4 (series) or 3.5 (parallel), times the skin factor (3.6)."""
    m = geometry.fibers_per_family
    per_fiber_set = geometry.resistivity_ohm_m * (geometry.b_alpha_m + geometry.b_beta_m)
    dc = per_fiber_set / geometry.conductor_area
    dc = dc * m if geometry.wiring is Wiring.SERIES else dc / m
    ratio, _ = wire_impedance_factors(geometry.wire_radius_m, frequency_hz, geometry.resistivity_ohm_m)
    return dc * ratio


def quality_factor(inductance_h: float, resistance_ohm: float, frequency_hz: float) -> float:
    """``Q = 2 pi f L / R`` (Eq 3.7)."""
    return 2.0 * math.pi * frequency_hz * inductance_h / resistance_ohm


def normalized_quality_factor(geometry: BraidGeometry, chi_value: float, frequency_hz: float) -> float:
    """``Q = 2 f mu m chi A_cond / (rho (1 + 1/eta))`` (Eq 3.8; DC resistance, either wiring)."""
    numerator = 2.0 * frequency_hz * MU0_H_PER_M * geometry.fibers_per_family * chi_value
    return numerator * geometry.conductor_area / (
        geometry.resistivity_ohm_m * (1.0 + 1.0 / geometry.eta)
    )


def resonant_frequency_hz(inductance_h: float, capacitance_f: float) -> float:
    """Tank resonance ``1 / (2 pi sqrt(L C))`` (Hz)."""
    if not (inductance_h > 0.0 and capacitance_f > 0.0):
        raise ModelError(
            f"resonance needs L > 0 and C > 0, got L = {inductance_h:g} H, C = {capacitance_f:g} F"
        )
    return 1.0 / (2.0 * math.pi * math.sqrt(inductance_h * capacitance_f))


class BraidDesign(NamedTuple):
    """Electrical figures of a Smart Braid at one state (Ch III-IV)."""

    state: BraidState
    inductance_h: float
    solenoid_inductance_h: float
    chi: float
    sensitivity_h_per_m: float
    dc_resistance_ohm: float
    resistance_ohm: float
    excitation_frequency_hz: float
    current_distribution: float
    quality_factor: float
    resonant_frequency_hz: float


def _operating_point(
    geometry: BraidGeometry, beta_rad: float, capacitance_f: float | None, frequency_hz: float
) -> tuple[float, float, float]:
    """``(L, f, Y)``: with a tank capacitor, f and the internal inductance made consistent."""
    external, internal_per_y = _external_matrix(geometry, beta_rad)
    for _ in range(_SELF_CONSISTENCY_ITERATIONS if capacitance_f is not None else 1):
        _, y = wire_impedance_factors(geometry.wire_radius_m, frequency_hz, geometry.resistivity_ohm_m)
        inductance = network_inductance(external + np.diag(y * internal_per_y), _groups(geometry))
        if capacitance_f is not None:
            frequency_hz = resonant_frequency_hz(inductance, capacitance_f)
    return inductance, frequency_hz, y


def braid_design(
    geometry: BraidGeometry,
    beta_rad: float,
    *,
    capacitance_f: float | None = None,
    frequency_hz: float | None = None,
) -> BraidDesign:
    """Inductance, resistance, Q and sensitivity of a Smart Braid at state ``beta``.

    The excitation frequency is the tank resonance with ``capacitance_f`` (internal inductance and
    resonance solved together), else ``frequency_hz``, else the seed's LCR meter's 30 kHz.

    Raises:
        ModelError: both a capacitance and a frequency are given, or a value is out of range.
        InfeasibleDesignError: the fibers do not fit at this state (Eq 2.26).
    """
    if capacitance_f is not None and frequency_hz is not None:
        raise ModelError("give a tank capacitance or an excitation frequency, not both")
    if capacitance_f is not None and not capacitance_f > 0.0:
        raise ModelError(f"capacitance must be > 0 F, got {capacitance_f:g}")
    start = DEFAULT_EXCITATION_FREQUENCY_HZ if frequency_hz is None else frequency_hz
    inductance, frequency, y = _operating_point(geometry, beta_rad, capacitance_f, start)
    resistance = braid_resistance_ohm(geometry, frequency)
    return BraidDesign(
        state=braid_state(geometry, beta_rad),
        inductance_h=inductance,
        solenoid_inductance_h=solenoid_inductance_h(geometry, beta_rad),
        chi=chi(geometry, inductance),
        sensitivity_h_per_m=sensitivity_h_per_m(geometry, beta_rad, y),
        dc_resistance_ohm=braid_resistance_ohm(geometry, 0.0),
        resistance_ohm=resistance,
        excitation_frequency_hz=frequency,
        current_distribution=y,
        quality_factor=quality_factor(inductance, resistance, frequency),
        resonant_frequency_hz=frequency if capacitance_f is not None else math.nan,
    )
