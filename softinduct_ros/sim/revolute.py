"""Simulated revolute joint of seed Ch V §5.2: two antagonistic Smart Braid muscles on a pulley.

Mechanics (Fig 5.4, Eqs 5.1 and 5.3). Muscle ``i`` has length ``l_i`` and a moving end of mass
``m_e``; the contractions ``x1 = l1,n - l1`` and ``x2 = l2 - l2,n`` (Eq 5.1) are taken up by the
pulley of radius ``r`` and by the compliant connections (stiffness ``k_i = 1 / (1/k_i)`` of
Table 5.1), which carry tension only (a cable cannot push)::

    T1 = k1 max(x1 - r alpha, 0)          T2 = k2 max(r alpha - x2, 0)        (Eq 5.3 when taut)
    m_e l1'' = T1 - F1(P1, l1) - c l1' - f1         m_e l2'' = T2 - F2(P2, l2) - c l2' - f2
    I alpha'' = r (T1 - T2) - b alpha' + tau_load + tau_stop

``F_i`` is the muscle tension of :mod:`softinduct_ros.sim.muscle` (physical model fitted to
Table 5.2), ``f_i`` the braid friction (:mod:`friction`, hysteresis), ``I ~ 2e-3 kg m^2`` and
``b ~ 1.2e-3 N m s`` (§5.2), ``tau_load`` the selectable gravity torque (0, +/-0.65 N m,
Fig 5.3), ``tau_stop`` a stiff end stop at +/-``joint_limit_rad``. The neutral lengths
``l_n = l0 (1 - eps_n)`` put both muscles at the contraction ratio ``eps_n`` at alpha = 0 with
taut, unstretched cables (§5.2.1).

Integration: semi-implicit Euler with sub-steps of at most ``integration_step_s``. The 18 kN/m
cable on the 50 g muscle end rings at ~100 Hz and the friction element is stiffer; both are
stable at 1 ms (the default). Measured against 0.25 ms sub-steps on a 45 deg pressure step: at
most 0.57 deg (0.09 deg RMS) apart during the transient, < 0.01 deg at rest.

Sensors: braid inductance per muscle (true), WIKA pressure transducers, encoder with 0.036 deg
resolution (§5.2.4) and the true cable tensions (the seed had a transducer on cable 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from softinduct_ros.models.mckibben import (
    ACTUATOR_1_CALIBRATION,
    ACTUATOR_2_CALIBRATION,
    PULLEY_RADIUS_M,
)
from softinduct_ros.sim.bed import PneumaticBed
from softinduct_ros.sim.checks import require_in_range, require_positive
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.friction import play_friction_scalar
from softinduct_ros.sim.instruments import InstrumentConfig, SampledInstrument
from softinduct_ros.sim.muscle import SEED_MUSCLE_1, SEED_MUSCLE_2, MuscleConfig, MuscleTables
from softinduct_ros.sim.plant import Observation, SimStatus
from softinduct_ros.sim.pneumatics import PneumaticConfig

__all__ = [
    "SEED_ENCODER",
    "SEED_LOAD_TORQUE_N_M",
    "SEED_REVOLUTE_PNEUMATICS",
    "RevoluteConfig",
    "RevoluteJoint",
]

#: Largest load torque of the seed's fixture (Fig 5.3 b, c).
SEED_LOAD_TORQUE_N_M: float = 0.65
#: Koyo TRDA-2E2500VD read at 1 kHz: 0.036 deg quadrature resolution (§5.2.4).
SEED_ENCODER = InstrumentConfig(rate_hz=1000.0, resolution=math.radians(0.036))
#: Regulators of the revolute joint: 0.31 MPa limit (§5.2.4).
SEED_REVOLUTE_PNEUMATICS = PneumaticConfig()
_STOP_STIFFNESS_N_M_PER_RAD = 200.0
_STOP_DAMPING_N_M_S = 0.5


@dataclass(frozen=True)
class RevoluteConfig:
    """The revolute test bed (defaults: the seed's fixture).

    Attributes:
        muscles: actuator 1 and 2.
        compliance_m_per_n: connection compliances ``1/k`` (Table 5.1: 0.0547 and 0.110 mm/N).
        pulley_radius_m: ``r`` (25.4 mm).
        inertia_kg_m2: load inertia ``I``.
        damping_n_m_s: viscous joint friction ``b``.
        neutral_contraction: contraction ratio of both muscles at alpha = 0 (cables just taut).
        load_torque_n_m: initial external torque (gravity of the offset masses), positive
            in the direction of positive alpha.
        joint_limit_rad: end stops.
        encoder: encoder sampling (0.036 deg quantisation).
        pneumatics: regulators (0.31 MPa limit, §5.2.4).
        integration_step_s: longest internal step.
    """

    muscles: tuple[MuscleConfig, MuscleConfig] = (SEED_MUSCLE_1, SEED_MUSCLE_2)
    compliance_m_per_n: tuple[float, float] = (
        ACTUATOR_1_CALIBRATION.compliance_m_per_n, ACTUATOR_2_CALIBRATION.compliance_m_per_n
    )
    pulley_radius_m: float = PULLEY_RADIUS_M
    inertia_kg_m2: float = 2e-3
    damping_n_m_s: float = 1.2e-3
    neutral_contraction: float = 0.10
    load_torque_n_m: float = 0.0
    joint_limit_rad: float = math.radians(90.0)
    encoder: InstrumentConfig = SEED_ENCODER
    pneumatics: PneumaticConfig = SEED_REVOLUTE_PNEUMATICS
    integration_step_s: float = 1e-3

    def __post_init__(self) -> None:
        owner = "RevoluteConfig"
        if len(self.muscles) != 2 or len(self.compliance_m_per_n) != 2:
            raise SimConfigError("RevoluteConfig needs exactly two muscles and two compliances")
        require_positive(owner, pulley_radius_m=self.pulley_radius_m, inertia_kg_m2=self.inertia_kg_m2,
                         compliance_1=self.compliance_m_per_n[0], compliance_2=self.compliance_m_per_n[1])
        require_in_range(owner, "damping_n_m_s", self.damping_n_m_s, 0.0, 10.0)
        require_in_range(owner, "neutral_contraction", self.neutral_contraction, 0.02, 0.3)
        require_in_range(owner, "load_torque_n_m", self.load_torque_n_m, -5.0, 5.0)
        require_in_range(owner, "joint_limit_rad", self.joint_limit_rad, 0.1, math.pi)
        require_in_range(owner, "integration_step_s", self.integration_step_s, 1e-5, 1e-3)

    @property
    def neutral_lengths_m(self) -> np.ndarray:
        """``l_n`` of both muscles (m)."""
        return np.array([m.rest_length_m * (1.0 - self.neutral_contraction) for m in self.muscles])


class RevoluteJoint(PneumaticBed):
    """The revolute test bed; ``step(valve_command_pa (2,), dt_s) -> Observation``.

    Truth names: ``alpha`` (rad, true), ``alpha_encoder`` (rad, quantised), ``cable_tension_1``,
    ``cable_tension_2`` (N, true).

    Args:
        config: the bed.
        seed: noise seed.
        tables: prebuilt muscle tables (to share between beds; default: built from ``config``).
    """

    def __init__(self, config: RevoluteConfig = RevoluteConfig(), seed: int | None = 0,
                 tables: MuscleTables | None = None) -> None:
        super().__init__(config.pneumatics, ("muscle_1", "muscle_2"), config.integration_step_s, seed)
        self.config = config
        self.tables = tables or MuscleTables(config.muscles)
        self.truth_names = ("alpha", "alpha_encoder", "cable_tension_1", "cable_tension_2")
        self._stiffness = [1.0 / c for c in config.compliance_m_per_n]
        self._neutral = config.neutral_lengths_m.tolist()
        self._length_range_m = self.tables.length_range_m
        self._encoder = SampledInstrument(config.encoder, 1)
        self.load_torque_n_m = config.load_torque_n_m
        self.reset()

    @property
    def inductance_range_h(self) -> tuple[float, float]:
        """(min, max) tabulated coil inductance (H)."""
        return self.tables.inductance_range_h()

    @property
    def length_m(self) -> np.ndarray:
        """True muscle lengths (m), a copy, ``(2,)``."""
        return np.array(self._length_m)

    @property
    def length_rate_m_s(self) -> np.ndarray:
        """Rates of the muscle lengths (m/s), a copy, ``(2,)``."""
        return np.array(self._length_rate_m_s)

    @property
    def friction_n(self) -> np.ndarray:
        """Braid friction forces (N), a copy, ``(2,)``."""
        return np.array(self._friction_n)

    def reset(self) -> None:
        """Vented muscles at rest length, joint at 0 rad, time 0."""
        self.alpha_rad, self.omega_rad_s = 0.0, 0.0
        self._length_m = self.tables.rest_length_m.tolist()
        self._length_rate_m_s = [0.0, 0.0]
        self._friction_n = [0.0, 0.0]
        self._look_up_rows()
        self._reset_pneumatics()
        self._encoder.reset()

    def set_load(self, *, load_torque_n_m: float) -> None:
        """Change the external load torque (N m)."""
        self.load_torque_n_m = float(load_torque_n_m)

    def cable_tension_n(self) -> np.ndarray:
        """Tension of both connections (N), zero when slack (Eq 5.3 with a one-sided spring)."""
        return np.array(self._cable_tensions_n())

    def _cable_tensions_n(self) -> tuple[float, float]:
        r_alpha = self.config.pulley_radius_m * self.alpha_rad
        (l1, l2), (n1, n2), (k1, k2) = self._length_m, self._neutral, self._stiffness
        return k1 * max((n1 - l1) - r_alpha, 0.0), k2 * max(r_alpha - (l2 - n2), 0.0)

    def _stop_torque_n_m(self) -> float:
        excess = abs(self.alpha_rad) - self.config.joint_limit_rad
        if excess <= 0.0:
            return 0.0
        self._flag(SimStatus.JOINT_LIMIT)
        return -math.copysign(_STOP_STIFFNESS_N_M_PER_RAD * excess, self.alpha_rad) - _STOP_DAMPING_N_M_S * self.omega_rad_s

    def _look_up_rows(self) -> None:
        """Table rows (force per Pa, volume, dV/dl, inductance) of both muscles at their lengths."""
        lookup = self.tables.table.row_at
        self._rows = (lookup(0, self._length_m[0]), lookup(1, self._length_m[1]))

    def _substep(self, setpoint_pa: list[float], h_s: float) -> None:
        lengths, rates = self._length_m, self._length_rate_m_s
        (force_per_pa_1, volume_1, slope_1, _), (force_per_pa_2, volume_2, slope_2, _) = self._rows
        pressure = self.pneumatics.step(setpoint_pa, (volume_1, volume_2), (slope_1 * rates[0], slope_2 * rates[1]), h_s)
        constants = self.tables.constants
        muscle = (constants[0].tension_n(force_per_pa_1, pressure[0], lengths[0]),
                  constants[1].tension_n(force_per_pa_2, pressure[1], lengths[1]))
        cable = self._cable_tensions_n()
        if cable[0] == 0.0 or cable[1] == 0.0:
            self._flag(SimStatus.CABLE_SLACK)
        cfg = self.config
        torque = cfg.pulley_radius_m * (cable[0] - cable[1]) - cfg.damping_n_m_s * self.omega_rad_s
        torque += self.load_torque_n_m + self._stop_torque_n_m()
        self.omega_rad_s += torque / cfg.inertia_kg_m2 * h_s
        for i in (0, 1):
            self._advance_muscle(i, cable[i], muscle[i], h_s)
        self.alpha_rad += self.omega_rad_s * h_s
        self._look_up_rows()

    def _advance_muscle(self, i: int, cable_n: float, tension_n: float, h_s: float) -> None:
        """Semi-implicit Euler of muscle ``i``'s end: rate, braid friction, clamped length."""
        c = self.tables.constants[i]
        rate = self._length_rate_m_s[i]
        accel = (cable_n - tension_n - c.damping_n_s_per_m * rate - self._friction_n[i]) / c.end_mass_kg
        rate = rate + accel * h_s
        step_m = rate * h_s
        self._friction_n[i] = play_friction_scalar(self._friction_n[i], step_m, c.friction_stiffness_n_per_m,
                                                   c.friction_limit_n(tension_n))
        low, high = self._length_range_m
        self._length_m[i] = min(max(self._length_m[i] + step_m, low), high)
        self._length_rate_m_s[i] = rate

    def _observation(self, status: SimStatus) -> Observation:
        lengths = self._length_m
        inductance = np.array([self._rows[0][3], self._rows[1][3]])
        encoder = self._encoder.update(self._time_s, lambda: (self.alpha_rad,), self.rng)
        tension = self._cable_tensions_n()
        return self._observation_of(
            status, inductance, np.array(lengths),
            np.array([self.alpha_rad, encoder[0], tension[0], tension[1]]),
            np.array([self.omega_rad_s, math.nan, math.nan, math.nan]),
        )
