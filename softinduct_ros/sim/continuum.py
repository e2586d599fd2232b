"""Simulated continuum manipulator of seed Ch V §5.3: two Smart Braid muscles on a flexible spine.

Kinematics (Eq 5.10): the spine (two 0.83 mm Delrin strips, §5.3.4) keeps its length ``s``; the
muscles ride at the moment arm ``r_c`` (half the muscle diameter at length ``s`` plus half the
spine) on either side, so under constant curvature with tip angle ``alpha``::

    l1 = s - r_c alpha        l2 = s + r_c alpha

Statics and dynamics: the muscle tensions bend the spine (virtual work of the lengths above),
resisted by the spine's bending stiffness ``EI / s``, viscous damping and friction::

    J alpha'' = r_c (F1(P1, l1) - F2(P2, l2)) - (EI / s) alpha - c alpha' - M_f

``F_i`` is the muscle tension of :mod:`softinduct_ros.sim.muscle` for the bed's muscles
(:data:`SEED_CONTINUUM_MUSCLES`, below; their asymmetry gives a nonzero ``b_cp``), ``M_f`` a
play-type friction moment (:mod:`friction`) whose sliding limit grows with the muscle tensions
(braid-on-bladder and spine-tie friction, ``mu_f r_c (F1 + F2) + M_0``). The friction produces
the pressure-angle hysteresis of Fig 5.15.

The muscles are Table 5.2's two actuators with their onset of tension at ``P_th = 0.05 MPa``:
§5.3.2 chose ``P_base = 0.05 MPa`` "to roughly correspond to the onset of actuator motion under
no-load conditions", and Eq 5.5 with Table 5.2 itself gives zero force at full length
(``eps = 0``, the straight spine) at 46.9 and 48.1 kPa. With ``P_th`` fixed there, ``eta`` and
``k`` are refitted by least squares to Table 5.2 over its calibration domain as in
:mod:`~softinduct_ros.sim.muscle` (RMS / max deviation on a 22 x 21 grid of the domain 4.7 / 13.5 N
and 7.7 / 20.5 N, against 4.1 / 12.4 N and 6.2 / 17.0 N with the free ``P_th`` of 64.8 / 70.4 kPa;
within Table 5.2's scatter, R^2 = 0.66 / 0.87). The free fit put the onset 15-20 kPa above ``P_base``, so every
``|Delta P|`` below that was a dead band in which Eq 5.12's pressures moved nothing, unlike the
seed's bed. The seed gives neither ``k_stop`` nor the friction: ``k_stop = 4.1 kN/m``,
``mu_f = 0.2`` and ``M_0 = 0.07 N m`` were identified so that a linear fit of angle on the
measured pressure difference over the §5.3.2 calibration ramps (+/-0.1 MPa, five times in ten
minutes) has R^2 = 0.825 and a slope of 596 deg/MPa (seed, Table 5.4: 0.826 and 597 deg/MPa);
``softinduct_ros.bench.sim`` reports the values of the current build. The offset is -6.4 deg
(seed +3.45 deg; which of the seed's muscles is "1" on this bed is not stated). The pre-sliding
stiffness (20 N m/rad), ``J`` and ``c`` are not from the seed either; the closed-loop steady-state
error depends on them strongly (stick-slip hunting of the integrating loop of Eqs 5.14-5.16),
Table 5.4 hardly (R^2 0.833 / 0.852 and 589 / 573 deg/MPa at 5.6 / 2 N m/rad).

Ground truth: a camera at 120 fps with pixel-level angle noise (§5.3.4). Pressures are limited to
0.20 MPa (§5.3.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from softinduct_ros.sim.bed import PneumaticBed
from softinduct_ros.sim.checks import require_in_range, require_positive
from softinduct_ros.sim.friction import play_friction_scalar
from softinduct_ros.sim.instruments import InstrumentConfig, SampledInstrument
from softinduct_ros.sim.muscle import SEED_MUSCLE_1, SEED_MUSCLE_2, MuscleConfig, MuscleTables
from softinduct_ros.sim.plant import Observation, SimStatus
from softinduct_ros.sim.pneumatics import PneumaticConfig

__all__ = [
    "SEED_CAMERA",
    "SEED_CONTINUUM_MAX_PRESSURE_PA",
    "SEED_CONTINUUM_MUSCLES",
    "SEED_CONTINUUM_PNEUMATICS",
    "SEED_CONTINUUM_THRESHOLD_PRESSURE_PA",
    "ContinuumConfig",
    "ContinuumManipulator",
]

#: System pressure limit of the continuum manipulator (§5.3.4).
SEED_CONTINUUM_MAX_PRESSURE_PA: float = 0.20e6
#: 120 fps camera tracking two tip points (§5.3.4); 0.3 deg noise assumed.
SEED_CAMERA = InstrumentConfig(rate_hz=120.0, noise_rms=math.radians(0.3))
#: Onset of muscle tension on the continuum bed: ``P_base`` of §5.3.2 (module docstring), Pa.
SEED_CONTINUUM_THRESHOLD_PRESSURE_PA: float = 0.05e6


def _continuum_muscle(muscle: MuscleConfig, force_efficiency: float, end_effect_k: float) -> MuscleConfig:
    """A Table 5.2 actuator refitted with ``P_th`` at the continuum bed's onset of motion."""
    return replace(muscle, geometry=replace(muscle.geometry, end_effect_k=end_effect_k),
                   force_efficiency=force_efficiency, threshold_pressure_pa=SEED_CONTINUUM_THRESHOLD_PRESSURE_PA,
                   end_stop_stiffness_n_per_m=4100.0)


#: Table 5.2's actuators 1 and 2 with ``P_th`` at the onset of motion, ``eta`` and ``k`` refitted to
#: Table 5.2 with that ``P_th``, and the end stop identified from Table 5.4 (module docstring).
SEED_CONTINUUM_MUSCLES: tuple[MuscleConfig, MuscleConfig] = (
    _continuum_muscle(SEED_MUSCLE_1, 0.504, 1.366), _continuum_muscle(SEED_MUSCLE_2, 0.736, 1.539))
SEED_CONTINUUM_PNEUMATICS = PneumaticConfig(
    max_pressure_pa=SEED_CONTINUUM_MAX_PRESSURE_PA, relief_pressure_pa=SEED_CONTINUUM_MAX_PRESSURE_PA + 10e3
)


@dataclass(frozen=True)
class ContinuumConfig:
    """The continuum test bed.

    Attributes:
        muscles: muscle 1 (bends towards positive alpha when it contracts) and muscle 2.
        spine_length_m: ``s``; the muscles' rest length by default (straight at their onset).
        spine_modulus_pa: Delrin Young's modulus.
        spine_width_m: width of the strips (not in the seed; 25 mm assumed).
        spine_thickness_m: thickness of one strip (0.83 mm, §5.3.4).
        spine_strips: number of strips (2).
        tip_inertia_kg_m2: ``J`` of muscles, spine and tip about the base.
        damping_n_m_s: ``c``.
        friction_coefficient: ``mu_f``.
        friction_floor_n_m: ``M_0``.
        friction_stiffness_n_m_per_rad: pre-sliding stiffness of the friction element.
        angle_limit_rad: bending stops.
        camera: camera sampling (120 fps) and angle noise.
        pneumatics: regulators (0.20 MPa limit).
        integration_step_s: longest internal step.
    """

    muscles: tuple[MuscleConfig, MuscleConfig] = SEED_CONTINUUM_MUSCLES
    spine_length_m: float = SEED_MUSCLE_1.rest_length_m
    spine_modulus_pa: float = 2.8e9
    spine_width_m: float = 0.025
    spine_thickness_m: float = 0.83e-3
    spine_strips: int = 2
    tip_inertia_kg_m2: float = 3e-3
    damping_n_m_s: float = 0.03
    friction_coefficient: float = 0.2
    friction_floor_n_m: float = 0.07
    friction_stiffness_n_m_per_rad: float = 20.0
    angle_limit_rad: float = math.radians(120.0)
    camera: InstrumentConfig = SEED_CAMERA
    pneumatics: PneumaticConfig = SEED_CONTINUUM_PNEUMATICS
    integration_step_s: float = 1e-3

    def __post_init__(self) -> None:
        owner = "ContinuumConfig"
        require_positive(owner, spine_length_m=self.spine_length_m, spine_modulus_pa=self.spine_modulus_pa,
                         spine_width_m=self.spine_width_m, spine_thickness_m=self.spine_thickness_m,
                         tip_inertia_kg_m2=self.tip_inertia_kg_m2,
                         friction_stiffness_n_m_per_rad=self.friction_stiffness_n_m_per_rad)
        require_in_range(owner, "spine_strips", self.spine_strips, 1, 10)
        require_in_range(owner, "damping_n_m_s", self.damping_n_m_s, 0.0, 10.0)
        require_in_range(owner, "friction_coefficient", self.friction_coefficient, 0.0, 1.0)
        require_in_range(owner, "friction_floor_n_m", self.friction_floor_n_m, 0.0, 1.0)
        require_in_range(owner, "angle_limit_rad", self.angle_limit_rad, 0.1, math.pi)
        require_in_range(owner, "integration_step_s", self.integration_step_s, 1e-5, 2e-3)
        for muscle in self.muscles:
            low, high = muscle.min_length_fraction, muscle.max_length_fraction
            require_in_range(owner, "spine_length_m", self.spine_length_m, low * muscle.rest_length_m,
                             high * muscle.rest_length_m)

    @property
    def spine_stiffness_n_m_per_rad(self) -> float:
        """Bending stiffness of the spine for the tip angle, ``E I / s`` (N m/rad)."""
        inertia = self.spine_strips * self.spine_width_m * self.spine_thickness_m**3 / 12.0
        return self.spine_modulus_pa * inertia / self.spine_length_m


class ContinuumManipulator(PneumaticBed):
    """The continuum test bed; ``step(valve_command_pa (2,), dt_s) -> Observation``.

    Truth names: ``alpha`` (rad, true tip angle) and ``alpha_camera`` (rad, 120 fps, noisy).

    Args:
        config: the bed.
        seed: noise seed.
        tables: prebuilt tables of ``config.muscles`` (tables of other muscles, e.g. the revolute
            bed's, are not used: the bed builds its own).
    """

    def __init__(self, config: ContinuumConfig = ContinuumConfig(), seed: int | None = 0,
                 tables: MuscleTables | None = None) -> None:
        super().__init__(config.pneumatics, ("muscle_1", "muscle_2"), config.integration_step_s, seed)
        self.config = config
        usable = tables is not None and tables.configs == tuple(config.muscles)
        self.tables = tables if usable else MuscleTables(config.muscles)
        self.truth_names = ("alpha", "alpha_camera")
        straight = self.tables.table(np.full(2, config.spine_length_m))
        diameter = np.sqrt(4.0 * straight[1] / (math.pi * config.spine_length_m))
        #: Moment arm ``r_c`` of each muscle (m): its radius at length s plus half the spine.
        self.moment_arm_m = float(np.mean(diameter)) / 2.0 + config.spine_thickness_m
        self._camera = SampledInstrument(config.camera, 1)
        self._spine_stiffness_n_m_per_rad = config.spine_stiffness_n_m_per_rad
        self.reset()

    @property
    def inductance_range_h(self) -> tuple[float, float]:
        """(min, max) tabulated coil inductance (H)."""
        return self.tables.inductance_range_h()

    def reset(self) -> None:
        """Vented muscles, straight spine, time 0."""
        self._alpha_rad, self.omega_rad_s, self.friction_n_m = 0.0, 0.0, 0.0
        self._look_up_rows()
        self._reset_pneumatics()
        self._camera.reset()

    @property
    def alpha_rad(self) -> float:
        """True tip angle (rad)."""
        return self._alpha_rad

    def set_load(self) -> None:
        """The continuum bed has no selectable load."""

    def muscle_lengths_m(self, alpha_rad: float) -> np.ndarray:
        """Muscle lengths at tip angle ``alpha`` (Eq 5.10), m."""
        return np.array(self._lengths_m(alpha_rad))

    def _lengths_m(self, alpha_rad: float) -> tuple[float, float]:
        bend = self.moment_arm_m * alpha_rad
        return self.config.spine_length_m - bend, self.config.spine_length_m + bend

    def _look_up_rows(self) -> None:
        """Muscle lengths at the current angle and their table rows (force per Pa, volume, dV/dl, L)."""
        lookup = self.tables.table.row_at
        self._lengths = self._lengths_m(self._alpha_rad)
        self._rows = (lookup(0, self._lengths[0]), lookup(1, self._lengths[1]))

    def _substep(self, setpoint_pa: list[float], h_s: float) -> None:
        cfg, constants = self.config, self.tables.constants
        l1, l2 = self._lengths
        (force_per_pa_1, volume_1, slope_1, _), (force_per_pa_2, volume_2, slope_2, _) = self._rows
        length_rate = self.moment_arm_m * self.omega_rad_s
        pressure = self.pneumatics.step(setpoint_pa, (volume_1, volume_2), (slope_1 * -length_rate, slope_2 * length_rate),
                                        h_s)
        tension_1 = constants[0].tension_n(force_per_pa_1, pressure[0], l1)
        tension_2 = constants[1].tension_n(force_per_pa_2, pressure[1], l2)
        moment = self.moment_arm_m * (tension_1 - tension_2) - self._spine_stiffness_n_m_per_rad * self._alpha_rad
        moment -= cfg.damping_n_m_s * self.omega_rad_s + self.friction_n_m + self._stop_moment()
        self.omega_rad_s += moment / cfg.tip_inertia_kg_m2 * h_s
        step_rad = self.omega_rad_s * h_s
        limit = cfg.friction_coefficient * self.moment_arm_m * (tension_1 + tension_2) + cfg.friction_floor_n_m
        self.friction_n_m = play_friction_scalar(self.friction_n_m, step_rad, cfg.friction_stiffness_n_m_per_rad, limit)
        self._alpha_rad += step_rad
        self._look_up_rows()

    def _stop_moment(self) -> float:
        excess = abs(self._alpha_rad) - self.config.angle_limit_rad
        if excess <= 0.0:
            return 0.0
        self._flag(SimStatus.JOINT_LIMIT)
        return math.copysign(50.0 * excess, self._alpha_rad)

    def _observation(self, status: SimStatus) -> Observation:
        l1, l2 = self._lengths
        camera = self._camera.update(self._time_s, lambda: (self._alpha_rad,), self.rng)
        return self._observation_of(
            status, np.array([self._rows[0][3], self._rows[1][3]]), np.array([l1, l2]),
            np.array([self._alpha_rad, camera[0]]),
            np.array([self.omega_rad_s, math.nan]),
        )
