"""Simulated Smart Braid McKibben muscle: tension, chamber volume and braid inductance vs length.

Tension (N) of muscle ``i`` at gauge pressure ``P`` and length ``l``::

    F = eta_i F_phys(max(P - P_th,i, 0), l; k_i) + k_stop max(l - l0, 0)

``F_phys`` is :func:`softinduct_ros.models.mckibben.physical_force_n` (ideal braid, Tondu-Lopez
end-effect factor ``k``). The ideal braid over-predicts the seed's muscles (about 334 N at
0.31 MPa and full length against 137 N from Eq 5.5), so ``eta`` (force efficiency: bladder
elasticity, friction, the inner PET braid), ``P_th`` (pressure needed to expand the bladder
against its elasticity before the braid carries load) and ``k`` were fitted by least squares
to the seed's Table 5.2 polynomials over their calibration domain (0.1-0.31 MPa, contraction
ratio 0-0.2, where the fit is positive):

==========  =====  ========  =====  ================================
muscle      eta    P_th      k      RMS / max deviation from Eq 5.5
==========  =====  ========  =====  ================================
actuator 1  0.547  64.8 kPa  1.357  4.2 N / 12.2 N (range 1-137 N)
actuator 2  0.827  70.4 kPa  1.528  6.4 N / 15.7 N (range 1-207 N)
==========  =====  ========  =====  ================================

(the seed's own fits have R^2 = 0.66 and 0.87, so these deviations are within its scatter).
Beyond its rest length the braid and bladder resist stretching with ``k_stop``; the seed gives no
value; the default 3.5 kN/m was first identified from the continuum manipulator's calibration
slope (a_cp ~ 580 deg/MPa against the seed's 597, Table 5.4). The continuum bed now has its
own muscles, refitted with their onset at P_base and k_stop = 4.1 kN/m
(:data:`softinduct_ros.sim.continuum.SEED_CONTINUUM_MUSCLES`); the revolute bed keeps these.

Coil inductance comes from :func:`softinduct_ros.models.braid.braid_inductance_table` for the
seed's Ch III-IV sensor braid (8 fibers per family in series, 22 AWG, a = 0.42 mm, 1.346 mm
OD, eta = 1; Ch V's sensors "were fabricated in the same manner", §5.4), scaled to the 29 cm
active length, in the seed's own simulation convention (§3.4.1, ``D_alpha = D_beta``): both fiber
families on one cylinder with their crossings not separated
(:attr:`~softinduct_ros.models.braid.BraidLayout.COINCIDENT`). That gives 3.05 / 4.94 / 6.88 uH
at 290 / 261 / 232.5 mm, 6.63e-8 H/mm (least squares over that stroke, R^2 = 0.9998), against Ch IV's
measured 2.96 / 6.88 uH and 6.81e-8 H/mm (Eq 4.2) and Ch V's 7.4e-8 H/mm (§5.4); a woven braid
with crossings one fiber diameter apart would give 3.53 / 6.90 uH and 5.9e-8 H/mm. The filament
model is tabulated once at ``braid_table_points`` lengths (cached per process), splined and
resampled onto the fine uniform grid that the simulator interpolates per step. The volume uses the braid kinematics
(:func:`softinduct_ros.models.free.mckibben_braid_state`, ``V = pi D^2 l / 4``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from softinduct_ros.models.braid import BraidGeometry, BraidLayout, braid_inductance_table
from softinduct_ros.models.free import mckibben_braid_state
from softinduct_ros.models.mckibben import (
    SEED_ACTIVE_LENGTH_M,
    SEED_BRAID_FIBER_LENGTH_M,
    SEED_BRAID_LENGTH_M,
    SEED_BRAID_TURNS,
    SEED_MUSCLE_GEOMETRY,
    McKibbenGeometry,
    physical_force_n,
)
from softinduct_ros.sim.checks import require_in_range, require_non_negative, require_positive
from softinduct_ros.sim.tables import UniformTable

__all__ = [
    "SEED_MUSCLE_1",
    "SEED_MUSCLE_2",
    "SEED_SENSOR_BRAID",
    "MuscleConfig",
    "MuscleConstants",
    "MuscleTables",
    "braid_inductance_curve",
]

FloatArray = NDArray[np.float64]

_SCALE = SEED_ACTIVE_LENGTH_M / SEED_BRAID_LENGTH_M
#: The seed's Smart Braid (§3.4.4): 8 fibers per family in series, a = 0.42 mm, 1.346 mm OD,
#: b = 34 cm with 3.375 turns over a 30 cm braid; here its active 29 cm; crossings not separated
#: as in the seed's FastHenry2 model (§3.4.1; module docstring).
SEED_SENSOR_BRAID = BraidGeometry(
    eta=1.0,
    b_beta_m=SEED_BRAID_FIBER_LENGTH_M * _SCALE,
    turns_0=SEED_BRAID_TURNS * _SCALE,
    fibers_per_family=8,
    wire_radius_m=0.42e-3,
    fiber_diameter_m=1.346e-3,
    layout=BraidLayout.COINCIDENT,
)

_FINE_POINTS = 600


@dataclass(frozen=True)
class MuscleConfig:
    """One simulated muscle.

    Attributes:
        geometry: force-bearing braid (``end_effect_k`` from the Table 5.2 fit).
        force_efficiency: ``eta`` of the tension formula (module docstring).
        threshold_pressure_pa: ``P_th``, gauge.
        sensor_braid: the Smart Braid whose inductance is sensed.
        end_stop_stiffness_n_per_m: ``k_stop`` beyond the rest length.
        friction_fraction: braid friction limit as a fraction of the tension (hysteresis).
        friction_floor_n: friction limit at zero tension.
        friction_stiffness_n_per_m: pre-sliding stiffness of the friction element.
        damping_n_s_per_m: viscous damping of the muscle's length change (bladder).
        end_mass_kg: moving mass at the muscle's free end (end cap, cable end).
        min_length_fraction: shortest tabulated length over the rest length.
        max_length_fraction: longest tabulated length over the rest length.
        braid_table_points: lengths at which the filament model is evaluated.
    """

    geometry: McKibbenGeometry = SEED_MUSCLE_GEOMETRY
    force_efficiency: float = 1.0
    threshold_pressure_pa: float = 0.0
    sensor_braid: BraidGeometry = SEED_SENSOR_BRAID
    end_stop_stiffness_n_per_m: float = 3500.0
    friction_fraction: float = 0.04
    friction_floor_n: float = 0.2
    friction_stiffness_n_per_m: float = 4.0e4
    damping_n_s_per_m: float = 15.0
    end_mass_kg: float = 0.05
    min_length_fraction: float = 0.62
    max_length_fraction: float = 1.08
    braid_table_points: int = field(default=24)

    def __post_init__(self) -> None:
        owner = "MuscleConfig"
        require_in_range(owner, "force_efficiency", self.force_efficiency, 0.01, 1.0)
        require_in_range(owner, "threshold_pressure_pa", self.threshold_pressure_pa, 0.0, 0.2e6)
        require_in_range(owner, "friction_fraction", self.friction_fraction, 0.0, 0.5)
        require_non_negative(owner, friction_floor_n=self.friction_floor_n,
                             damping_n_s_per_m=self.damping_n_s_per_m)
        require_positive(owner, end_stop_stiffness_n_per_m=self.end_stop_stiffness_n_per_m,
                         friction_stiffness_n_per_m=self.friction_stiffness_n_per_m, end_mass_kg=self.end_mass_kg)
        require_in_range(owner, "min_length_fraction", self.min_length_fraction, 0.4, 0.95)
        longest = min(self.geometry.fiber_length_m, self.sensor_braid.b_beta_m) / self.geometry.rest_length_m
        require_in_range(owner, "max_length_fraction", self.max_length_fraction, 1.0, longest * 0.999)
        require_in_range(owner, "braid_table_points", self.braid_table_points, 6, 400)

    @property
    def rest_length_m(self) -> float:
        """Unpressurised (fully extended) active length l0 (m)."""
        return self.geometry.rest_length_m


#: Actuator 1 of the revolute joint, fitted to Table 5.2 row 1 (module docstring).
SEED_MUSCLE_1 = MuscleConfig(
    geometry=replace(SEED_MUSCLE_GEOMETRY, end_effect_k=1.357), force_efficiency=0.547, threshold_pressure_pa=64.8e3
)
#: Actuator 2 of the revolute joint, fitted to Table 5.2 row 2.
SEED_MUSCLE_2 = MuscleConfig(
    geometry=replace(SEED_MUSCLE_GEOMETRY, end_effect_k=1.528), force_efficiency=0.827, threshold_pressure_pa=70.4e3
)


@functools.lru_cache(maxsize=16)
def _braid_curve(braid: BraidGeometry, lengths_m: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(float(v) for v in braid_inductance_table(braid, np.array(lengths_m)))


def braid_inductance_curve(braid: BraidGeometry, lengths_m: FloatArray) -> FloatArray:
    """Filament-model inductance (H) of ``braid`` at ``lengths_m`` (cached per process)."""
    return np.array(_braid_curve(braid, tuple(float(x) for x in lengths_m)))


class MuscleConstants(NamedTuple):
    """Per-step constants of one muscle as Python floats (units of :class:`MuscleConfig`)."""

    threshold_pa: float
    rest_length_m: float
    stop_stiffness_n_per_m: float
    friction_fraction: float
    friction_floor_n: float
    friction_stiffness_n_per_m: float
    damping_n_s_per_m: float
    end_mass_kg: float

    @classmethod
    def of(cls, config: MuscleConfig) -> MuscleConstants:
        """The constants of ``config``."""
        return cls(config.threshold_pressure_pa, config.rest_length_m, config.end_stop_stiffness_n_per_m,
                   config.friction_fraction, config.friction_floor_n, config.friction_stiffness_n_per_m,
                   config.damping_n_s_per_m, config.end_mass_kg)

    def tension_n(self, force_per_pa: float, pressure_pa: float, length_m: float) -> float:
        """Scalar :meth:`MuscleTables.tension_n` of this muscle (N)."""
        return (force_per_pa * max(pressure_pa - self.threshold_pa, 0.0)
                + self.stop_stiffness_n_per_m * max(length_m - self.rest_length_m, 0.0))

    def friction_limit_n(self, tension_n: float) -> float:
        """Scalar :meth:`MuscleTables.friction_limit_n` of this muscle (N)."""
        return self.friction_fraction * abs(tension_n) + self.friction_floor_n


def _vector(configs: tuple[MuscleConfig, ...], name: str) -> FloatArray:
    return np.array([getattr(c, name) for c in configs], dtype=float)


class MuscleTables:
    """Per-length tables and parameter vectors of a set of muscles (built once).

    ``table(lengths)`` returns ``(4, n)``: tension per Pa of effective pressure (N/Pa), chamber
    volume (m^3), dV/dl (m^2) and coil inductance (H) of each muscle at its length;
    ``table.row_at(i, length)`` the same four of muscle ``i`` as floats.

    Args:
        configs: the muscles, in actuator order.
    """

    def __init__(self, configs: tuple[MuscleConfig, ...]) -> None:
        self.configs = tuple(configs)
        grid = _fine_grid(self.configs)
        rows = np.stack([_rows(c, grid) for c in self.configs], axis=1)
        self.table = UniformTable.from_grid(grid, rows)
        self.threshold_pa = _vector(self.configs, "threshold_pressure_pa")
        self.rest_length_m = _vector(self.configs, "rest_length_m")
        self.stop_stiffness_n_per_m = _vector(self.configs, "end_stop_stiffness_n_per_m")
        self.friction_fraction = _vector(self.configs, "friction_fraction")
        self.friction_floor_n = _vector(self.configs, "friction_floor_n")
        self.friction_stiffness_n_per_m = _vector(self.configs, "friction_stiffness_n_per_m")
        self.damping_n_s_per_m = _vector(self.configs, "damping_n_s_per_m")
        self.end_mass_kg = _vector(self.configs, "end_mass_kg")
        #: The same parameters per muscle as Python floats (the beds' per-step path).
        self.constants = tuple(MuscleConstants.of(c) for c in self.configs)

    @property
    def length_range_m(self) -> tuple[float, float]:
        """Tabulated length range (m); lengths are clamped to it."""
        return self.table.start, self.table.stop

    def inductance_range_h(self) -> tuple[float, float]:
        """(min, max) tabulated inductance (H)."""
        values = self.table.values[3]
        return float(values.min()), float(values.max())

    def tension_n(self, force_per_pa: FloatArray, pressure_pa: FloatArray, length_m: FloatArray) -> FloatArray:
        """Tension (N): ``force_per_pa max(P - P_th, 0) + k_stop max(l - l0, 0)`` (module docstring)."""
        effective = np.maximum(pressure_pa - self.threshold_pa, 0.0)
        return force_per_pa * effective + self.stop_stiffness_n_per_m * np.maximum(length_m - self.rest_length_m, 0.0)

    def friction_limit_n(self, tension_n: FloatArray) -> FloatArray:
        """Sliding limit of the braid friction (N): a fraction of the tension plus a floor."""
        return self.friction_fraction * np.abs(tension_n) + self.friction_floor_n


def _fine_grid(configs: tuple[MuscleConfig, ...]) -> FloatArray:
    low = max(c.min_length_fraction * c.rest_length_m for c in configs)
    high = min(c.max_length_fraction * c.rest_length_m for c in configs)
    return np.linspace(low, high, _FINE_POINTS)


def _rows(config: MuscleConfig, grid: FloatArray) -> FloatArray:
    """(4, n_points) rows of one muscle: force per Pa, volume, dV/dl, inductance."""
    force_per_pa = physical_force_n(1.0, np.minimum(grid, config.geometry.fiber_length_m), config.geometry)
    braid = mckibben_braid_state(config.geometry.fiber_length_m, config.geometry.turns, grid)
    volume = np.pi / 4.0 * braid.diameter_m**2 * grid
    coarse = np.linspace(grid[0], grid[-1], config.braid_table_points)
    inductance = CubicSpline(coarse, braid_inductance_curve(config.sensor_braid, coarse))(grid)
    return np.stack([config.force_efficiency * force_per_pa, volume, np.gradient(volume, grid), inductance])
