"""Simulated bellows-driven 2-DOF continuum joint of seed Ch VI (§6.2-6.4).

Structure (§6.2, Fig 6.3): four bellows at ``b = 4.9 cm`` around a central cable of length
``h = 19.7 cm``; the joint is two constant-curvature halves (proximal ``b``, distal ``a``) with
rotation vectors ``omega_h = [u_h, v_h, 0]`` (Eq 6.1). A 38 cm arm with a selectable end mass
(0-9 kg, §6.4.1) hangs from the distal plate (the joint is mounted upside down), and a lateral
force on the distal plate reproduces the string of §6.4.2.

Moments: bellows ``i`` pushes with ``P_i A`` at ``b`` from the cable, so every half feels
``M_u = b A (P2 - P4)`` and ``M_v = b A (P3 - P1)`` (the bellows span both halves); Eq 6.14's
``Delta P_2``, ``Delta P_3`` actuate u and v with a positive sign. Each half resists with a
bending stiffness that grows with the common-mode pressure of the antagonistic pair (the joint's
controllable passive stiffness, §6.1), ``k = k_ref (1 + g (P_mean - P_base))``; ``k_ref`` follows
from the seed's 0 kg calibration slope ``a_p = 0.084 MPa/rad`` (§6.4.3) as ``k_ref = 4 b A a_p``
(two halves in series, ``Delta P`` on both bellows of a pair). Plus viscous damping, a small
play-type friction (:mod:`friction`) and stops at the edge of the inductance table.

Dynamics, an approximation: each bending plane (v: towards bellows 1 = +x; u: towards -y) is a
planar two-link chain of constant-curvature halves carrying plate, arm and end mass; gravity and
the lateral force enter through the exact planar kinematics, differentiated numerically, with the
mass matrix from the same Jacobians (Coriolis terms and the coupling of the planes through
gravity are neglected; large simultaneous u and v bends are therefore approximate). The ground
truth is exact: the distal plate pose is the 3D composition ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)``
(Eq 6.2, :func:`softinduct_ros.models.bellows.section_transform`), read by an IMU-like sensor (the
orientation as one constant-curvature rotation vector, §6.4.1) and a motion-capture-like one
(plate position, §6.4.2). Coil inductances of L_1a, L_2a, L_3b, L_4b come from the bellows model's
precomputed :class:`~softinduct_ros.models.bellows.JointInductanceTable`, at the true bends or,
with ``coil_play_rad > 0``, at the bends the coils see through a play operator
(:func:`~softinduct_ros.sim.hysteresis.vector_play`, an optional non-ideality no calibration removes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from softinduct_ros.models.bellows import (
    SEED_CHANNELS,
    SEED_JOINT,
    BellowsJointGeometry,
    JointInductanceTable,
    section_transform,
)
from softinduct_ros.sim.bed import PneumaticBed
from softinduct_ros.sim.checks import require_in_range, require_non_negative, require_positive
from softinduct_ros.sim.friction import play_friction_scalar
from softinduct_ros.sim.hysteresis import vector_play
from softinduct_ros.sim.instruments import InstrumentConfig, SampledInstrument
from softinduct_ros.sim.plant import Observation, SimStatus
from softinduct_ros.sim.pneumatics import PneumaticConfig

__all__ = [
    "SEED_ARM_MASSES_KG",
    "SEED_BELLOWS_BASE_PRESSURE_PA",
    "SEED_BELLOWS_MAX_PRESSURE_PA",
    "SEED_BELLOWS_PNEUMATICS",
    "SEED_COIL_PLAY_RAD",
    "SEED_IMU",
    "SEED_MOTION_CAPTURE",
    "BellowsConfig",
    "BellowsJoint",
    "imu_rotation_vector",
    "planar_chain",
]

#: Bellows pressure limit (§6.2) and base pressure of Eq 6.14 (§6.4.1).
SEED_BELLOWS_MAX_PRESSURE_PA: float = 0.41e6
SEED_BELLOWS_BASE_PRESSURE_PA: float = 0.2e6
#: End masses of the calibration (§6.4.1).
SEED_ARM_MASSES_KG: tuple[float, ...] = (0.0, 2.3, 4.5, 6.8, 9.0)
#: IMU (3-Space Micro USB, §6.2) at 100 Hz, 0.05 deg noise assumed; Optitrack V120 Trio at 120 Hz,
#: 0.2 mm noise assumed (§6.4.2).
SEED_IMU = InstrumentConfig(rate_hz=100.0, noise_rms=math.radians(0.05))
SEED_MOTION_CAPTURE = InstrumentConfig(rate_hz=120.0, noise_rms=0.2e-3)
#: Coil play (``BellowsConfig.coil_play_rad``) at which ``softinduct simulate bellows --calibrate-to``
#: verifies at the seed's Table 6.3 orientation error, 1.11 deg (measured: 1.105 deg at 0.0097 rad;
#: the error grows ~linearly, 0.57 deg at 0.005, 2.27 at 0.02). Chosen from that calibration
#: figure alone, not from the closed loop; not the default (the default coils are ideal).
SEED_COIL_PLAY_RAD: float = 0.0097
#: Electronic regulators (Enfield TR, §6.2): 0.41 MPa limit; larger valves for the bellows.
SEED_BELLOWS_PNEUMATICS = PneumaticConfig(
    max_pressure_pa=SEED_BELLOWS_MAX_PRESSURE_PA, relief_pressure_pa=SEED_BELLOWS_MAX_PRESSURE_PA + 10e3,
    transducer_range_pa=0.6e6, dead_volume_m3=20e-6, sonic_conductance_m3_per_s_pa=3e-9,
)
_GRAVITY_M_S2 = 9.81
_FD_STEP_RAD = 1e-5
_STOP_STIFFNESS_N_M_PER_RAD = 400.0


def planar_chain(theta_b: np.ndarray, theta_a: np.ndarray, half_length_m: float, arm_length_m: float) -> np.ndarray:
    """Planar positions of plate, arm centre and arm tip for bends ``theta_b``, ``theta_a`` (rad).

    A constant-curvature half of arc ``s`` bent by ``theta`` ends at ``s ((1 - cos) / theta,
    sin / theta)``; the distal half is rotated by ``theta_b``; the arm continues along the plate
    normal at ``theta_a + theta_b``.

    Returns:
        ``(6,) + shape``: lateral and axial coordinates (m) of the plate, the arm centre and the tip.
    """
    s = half_length_m
    lateral_b, axial_b = _arc_end(theta_b, s)
    lateral_a, axial_a = _arc_end(theta_a, s)
    cos_b, sin_b = np.cos(theta_b), np.sin(theta_b)
    plate_w = lateral_b + lateral_a * cos_b + axial_a * sin_b
    plate_z = axial_b - lateral_a * sin_b + axial_a * cos_b
    total = theta_a + theta_b
    arm_w, arm_z = arm_length_m * np.sin(total), arm_length_m * np.cos(total)
    return np.stack([plate_w, plate_z, plate_w + 0.5 * arm_w, plate_z + 0.5 * arm_z, plate_w + arm_w, plate_z + arm_z])


def _arc_end(theta: np.ndarray, arc_m: float) -> tuple[np.ndarray, np.ndarray]:
    """End of a bent arc: ``arc (2 sin^2(theta / 2) / theta, sin(theta) / theta)`` (m), safe at 0."""
    safe = np.where(np.abs(theta) < 1e-12, 1e-12, theta)
    scale = arc_m / safe
    half_sine = np.sin(0.5 * theta)
    return 2.0 * scale * half_sine * half_sine, np.where(theta == 0.0, arc_m, scale * np.sin(theta))


def _chain_point(theta_b: float, theta_a: float, half_length_m: float,
                 arm_length_m: float) -> tuple[float, float, float, float, float, float]:
    """Scalar :func:`planar_chain` (same operations, same result) for the per-step path."""
    sin_b, sin_a = math.sin(theta_b), math.sin(theta_a)
    lateral_b, axial_b = _arc_end_scalar(theta_b, sin_b, half_length_m)
    lateral_a, axial_a = _arc_end_scalar(theta_a, sin_a, half_length_m)
    cos_b = math.cos(theta_b)
    plate_w = lateral_b + lateral_a * cos_b + axial_a * sin_b
    plate_z = axial_b - lateral_a * sin_b + axial_a * cos_b
    total = theta_a + theta_b
    arm_w, arm_z = arm_length_m * math.sin(total), arm_length_m * math.cos(total)
    return plate_w, plate_z, plate_w + 0.5 * arm_w, plate_z + 0.5 * arm_z, plate_w + arm_w, plate_z + arm_z


def _arc_end_scalar(theta: float, sin_theta: float, arc_m: float) -> tuple[float, float]:
    """Scalar :func:`_arc_end` given ``sin(theta)``."""
    scale = arc_m / (1e-12 if abs(theta) < 1e-12 else theta)
    half_sine = math.sin(0.5 * theta)
    return 2.0 * scale * half_sine * half_sine, arc_m if theta == 0.0 else scale * sin_theta


def imu_rotation_vector(rotation: np.ndarray) -> tuple[float, float]:
    """Rotation vector ``(u, v)`` of one constant-curvature section with this end rotation (Eq 6.2).

    Eq 6.2's third column is ``(zeta v, -zeta u, cos theta)``, so ``theta = acos(R22)`` and
    ``(u, v) = (-R12, R02) / zeta(theta)``.
    """
    theta = math.acos(max(-1.0, min(1.0, float(rotation[2, 2]))))
    zeta = float(np.sinc(theta / np.pi))
    return -float(rotation[1, 2]) / zeta, float(rotation[0, 2]) / zeta


@dataclass(frozen=True)
class BellowsConfig:
    """The bellows test bed (defaults: the seed's Pneubotics joint and fixture).

    Attributes:
        geometry: joint geometry (b, h, coils).
        effective_area_m2: bellows area ``A`` (mean of the 4.9/6.7 cm diameters).
        calibration_slope_pa_per_rad: ``a_p`` at 0 kg (0.084 MPa/rad).
        base_pressure_pa: ``P_base`` at which ``a_p`` was measured (0.2 MPa).
        stiffness_pressure_gain_per_pa: ``g``, relative stiffening per Pa of common-mode pressure.
        arm_length_m: arm on the distal plate (0.38 m).
        arm_mass_kg: arm mass (not in the seed; 0.6 kg assumed).
        plate_mass_kg: distal plate mass (assumed).
        end_mass_kg: selectable end mass (0-9 kg).
        lateral_force_n: force on the distal plate towards bellows 1 (+x), the §6.4.2 string.
        half_inertia_kg_m2: rotational inertia of each half's bellows (regularises the mass matrix).
        damping_n_m_s: viscous damping per half and plane.
        friction_limit_n_m: sliding limit of the play friction per half and plane.
        friction_stiffness_n_m_per_rad: its pre-sliding stiffness.
        table_grid_points: grid of the inductance table per axis (the bellows model's default 41).
        coil_play_rad: sensor hysteresis, in [0, 0.2] rad: each half's coils see a rotation vector
            ``(u, v)`` that follows the true one through a 2-D play of this radius (it stays put
            while within the radius, else is dragged along at the radius; a reversal lags by twice
            it), modelling windings that lag and slip on the convolutions. Only the inductances
            see it; 0 (default): the coils see the true bends.
        imu: IMU sampling and noise (rad).
        motion_capture: motion-capture sampling and noise (m).
        pneumatics: regulators (0.41 MPa limit, §6.2).
        integration_step_s: longest internal step.
    """

    geometry: BellowsJointGeometry = SEED_JOINT
    effective_area_m2: float = math.pi / 4.0 * 0.058**2
    calibration_slope_pa_per_rad: float = 0.084e6
    base_pressure_pa: float = SEED_BELLOWS_BASE_PRESSURE_PA
    stiffness_pressure_gain_per_pa: float = 2.5e-6
    arm_length_m: float = 0.38
    arm_mass_kg: float = 0.6
    plate_mass_kg: float = 0.3
    end_mass_kg: float = 0.0
    lateral_force_n: float = 0.0
    half_inertia_kg_m2: float = 2e-3
    damping_n_m_s: float = 1.5
    friction_limit_n_m: float = 0.3
    friction_stiffness_n_m_per_rad: float = 300.0
    table_grid_points: int = 41
    coil_play_rad: float = 0.0
    imu: InstrumentConfig = SEED_IMU
    motion_capture: InstrumentConfig = SEED_MOTION_CAPTURE
    pneumatics: PneumaticConfig = SEED_BELLOWS_PNEUMATICS
    integration_step_s: float = 1e-3

    def __post_init__(self) -> None:
        owner = "BellowsConfig"
        require_positive(owner, effective_area_m2=self.effective_area_m2,
                         calibration_slope_pa_per_rad=self.calibration_slope_pa_per_rad,
                         arm_length_m=self.arm_length_m, half_inertia_kg_m2=self.half_inertia_kg_m2,
                         friction_stiffness_n_m_per_rad=self.friction_stiffness_n_m_per_rad)
        require_non_negative(owner, base_pressure_pa=self.base_pressure_pa, arm_mass_kg=self.arm_mass_kg,
                             plate_mass_kg=self.plate_mass_kg, damping_n_m_s=self.damping_n_m_s,
                             friction_limit_n_m=self.friction_limit_n_m)
        require_in_range(owner, "end_mass_kg", self.end_mass_kg, 0.0, 20.0)
        require_in_range(owner, "lateral_force_n", self.lateral_force_n, -200.0, 200.0)
        require_in_range(owner, "stiffness_pressure_gain_per_pa", self.stiffness_pressure_gain_per_pa, 0.0, 1e-4)
        require_in_range(owner, "table_grid_points", self.table_grid_points, 8, 101)
        require_in_range(owner, "coil_play_rad", self.coil_play_rad, 0.0, 0.2)
        require_in_range(owner, "integration_step_s", self.integration_step_s, 1e-5, 2e-3)

    @property
    def reference_stiffness_n_m_per_rad(self) -> float:
        """``k_ref = 4 b A a_p`` per half (N m/rad)."""
        return 4.0 * self.geometry.bellows_offset_m * self.effective_area_m2 * self.calibration_slope_pa_per_rad


class BellowsJoint(PneumaticBed):
    """The bellows test bed; ``step(valve_command_pa (4,), dt_s) -> Observation``.

    Actuators ``bellows_1..4``; channel ``i`` is the coil circuit on bellows ``i`` (L_1a, L_2a,
    L_3b, L_4b), read at :attr:`coil_pose`, and its actuator length the sensed half's true
    centre-line (Eq 6.3). Truth names:
    ``u_a, v_a, u_b, v_b`` (rad, true), ``u_imu, v_imu`` (rad, IMU), ``x_mocap, y_mocap,
    z_mocap`` (m, distal plate in the base frame).

    Args:
        config: the bed.
        seed: noise seed.
        inductance_table: prebuilt table (to share between beds; building takes ~1-2 s).
    """

    def __init__(self, config: BellowsConfig = BellowsConfig(), seed: int | None = 0,
                 inductance_table: JointInductanceTable | None = None) -> None:
        names = ("bellows_1", "bellows_2", "bellows_3", "bellows_4")
        super().__init__(config.pneumatics, names, config.integration_step_s, seed,
                         channel_names=tuple(channel.name for channel in SEED_CHANNELS))
        self.config = config
        self.inductance_table = inductance_table or JointInductanceTable(
            config.geometry, n_grid=config.table_grid_points)
        self.truth_names = ("u_a", "v_a", "u_b", "v_b", "u_imu", "v_imu", "x_mocap", "y_mocap", "z_mocap")
        self._half_m = config.geometry.cable_length_m / 2.0
        self._reference_stiffness_n_m_per_rad = config.reference_stiffness_n_m_per_rad
        self._limit_rad = min(t.half_range_rad for t in self.inductance_table.tables.values()) - 0.02
        self._coil_play_rad = config.coil_play_rad
        self._imu = SampledInstrument(config.imu, 2)
        self._mocap = SampledInstrument(config.motion_capture, 3)
        self.end_mass_kg, self.lateral_force_n = config.end_mass_kg, config.lateral_force_n
        self.set_load()
        straight = self.inductance_table.inductances(0.0, 0.0, 0.0, 0.0)
        self._inductance_range_h = (float(straight.min()) * 0.6, float(straight.max()) * 1.6)
        self.reset()

    @property
    def inductance_range_h(self) -> tuple[float, float]:
        """Bracket of the coil inductances over the joint's range (H)."""
        return self._inductance_range_h

    def reset(self) -> None:
        """Vented bellows, straight joint (the coils see it straight), time 0.

        ``theta[plane, half]``: plane 0 = v, 1 = u; half 0 = b.
        """
        self._theta = [[0.0, 0.0], [0.0, 0.0]]
        self._coil_pose = [0.0, 0.0, 0.0, 0.0]
        self._rate = [[0.0, 0.0], [0.0, 0.0]]
        self._friction = [[0.0, 0.0], [0.0, 0.0]]
        self._reset_pneumatics()
        self._imu.reset()
        self._mocap.reset()

    @property
    def theta_rad(self) -> np.ndarray:
        """Bends ``theta[plane, half]`` (rad; plane 0 = v, 1 = u; half 0 = b), a copy, ``(2, 2)``."""
        return np.array(self._theta)

    @property
    def rate_rad_s(self) -> np.ndarray:
        """Their rates (rad/s), a copy, ``(2, 2)``."""
        return np.array(self._rate)

    @property
    def friction_n_m(self) -> np.ndarray:
        """Friction moments per plane and half (N m), a copy, ``(2, 2)``."""
        return np.array(self._friction)

    def set_load(self, *, end_mass_kg: float | None = None, lateral_force_n: float | None = None) -> None:
        """Change the end mass (kg) and/or the lateral force on the distal plate (N, towards +x)."""
        if end_mass_kg is not None:
            self.end_mass_kg = float(end_mass_kg)
        if lateral_force_n is not None:
            self.lateral_force_n = float(lateral_force_n)
        masses = (self.config.plate_mass_kg, self.config.arm_mass_kg, self.end_mass_kg)
        self._point_masses = tuple(m for m in masses for _ in range(2))

    @property
    def pose(self) -> tuple[float, float, float, float]:
        """``(u_a, v_a, u_b, v_b)`` (rad)."""
        (v_b, v_a), (u_b, u_a) = self._theta
        return u_a, v_a, u_b, v_b

    @property
    def coil_pose(self) -> tuple[float, float, float, float]:
        """``(u_a, v_a, u_b, v_b)`` (rad) the coils see: :attr:`pose` through the play ``coil_play_rad``."""
        if self._coil_play_rad == 0.0:
            return self.pose
        u_a, v_a, u_b, v_b = self._coil_pose
        return u_a, v_a, u_b, v_b

    def _plane_load(self, plane: int, theta_b: float, theta_a: float) -> tuple[float, ...]:
        """Gravity + lateral-force moments and mass matrix of one bending plane (module docstring).

        Central differences (step ``_FD_STEP_RAD``) of the planar chain's potential and positions.

        Returns:
            ``(Q_b, Q_a, M_bb, M_ba, M_aa)`` (N m and kg m^2).
        """
        cfg, d = self.config, _FD_STEP_RAD
        points = [_chain_point(b, a, self._half_m, cfg.arm_length_m)
                  for b, a in ((theta_b + d, theta_a), (theta_b - d, theta_a), (theta_b, theta_a + d),
                               (theta_b, theta_a - d))]
        lateral = self.lateral_force_n if plane == 0 else 0.0
        potential = [-_GRAVITY_M_S2 * (cfg.plate_mass_kg * p[1] + cfg.arm_mass_kg * p[3] + self.end_mass_kg * p[5])
                     - lateral * p[0] for p in points]
        scale = 0.5 / d
        jac_b = [scale * (x - y) for x, y in zip(points[0], points[1], strict=True)]
        jac_a = [scale * (x - y) for x, y in zip(points[2], points[3], strict=True)]
        rotary = cfg.arm_mass_kg * cfg.arm_length_m**2 / 12.0
        weighted_b = [w * j for w, j in zip(self._point_masses, jac_b, strict=True)]
        weighted_a = [w * j for w, j in zip(self._point_masses, jac_a, strict=True)]
        return (-scale * (potential[0] - potential[1]), -scale * (potential[2] - potential[3]),
                sum(w * j for w, j in zip(weighted_b, jac_b, strict=True)) + rotary + cfg.half_inertia_kg_m2,
                sum(w * j for w, j in zip(weighted_b, jac_a, strict=True)) + rotary,
                sum(w * j for w, j in zip(weighted_a, jac_a, strict=True)) + rotary + cfg.half_inertia_kg_m2)

    def _substep(self, setpoint_pa: list[float], h_s: float) -> None:
        cfg = self.config
        area, offset = cfg.effective_area_m2, cfg.geometry.bellows_offset_m
        (v_b, v_a), (u_b, u_a) = self._theta
        (rv_b, rv_a), (ru_b, ru_a) = self._rate
        bend_v, bend_u, rate_v, rate_u = v_b + v_a, u_b + u_a, rv_b + rv_a, ru_b + ru_a
        full = 2.0 * self._half_m
        volume = [area * (full + offset * x) for x in (-bend_v, bend_u, bend_v, -bend_u)]
        rate_scale = area * offset
        p = self.pneumatics.step(setpoint_pa, volume, [rate_scale * x for x in (-rate_v, rate_u, rate_v, -rate_u)], h_s)
        lever = offset * area
        drives = (lever * (p[2] - p[0]), lever * (p[1] - p[3]))
        commons = ((p[0] + p[2]) * 0.5, (p[1] + p[3]) * 0.5)
        for plane in (0, 1):
            stiffness = self._reference_stiffness_n_m_per_rad * max(
                1.0 + cfg.stiffness_pressure_gain_per_pa * (commons[plane] - cfg.base_pressure_pa), 0.2)
            self._advance_plane(plane, drives[plane], stiffness, h_s)
        if self._coil_play_rad > 0.0:
            self._drag_coils()

    def _drag_coils(self) -> None:
        """Move each half's seen rotation vector through the play (:func:`vector_play`)."""
        (v_b, v_a), (u_b, u_a) = self._theta
        seen, radius = self._coil_pose, self._coil_play_rad
        seen[0], seen[1] = vector_play(seen[0], seen[1], u_a, v_a, radius)
        seen[2], seen[3] = vector_play(seen[2], seen[3], u_b, v_b, radius)

    def _advance_plane(self, plane: int, drive_n_m: float, stiffness_n_m_per_rad: float, h_s: float) -> None:
        """Semi-implicit Euler of one bending plane's two halves (b, a): moments, mass matrix, friction."""
        cfg = self.config
        theta, rate, friction = self._theta[plane], self._rate[plane], self._friction[plane]
        q_b, q_a, m_bb, m_ba, m_aa = self._plane_load(plane, theta[0], theta[1])
        moment = [drive_n_m - stiffness_n_m_per_rad * theta[h] - cfg.damping_n_m_s * rate[h] - friction[h]
                  + (external + self._stop_moment(theta[h])) for h, external in ((0, q_b), (1, q_a))]
        scale = h_s / (m_bb * m_aa - m_ba * m_ba)
        accel = (m_aa * moment[0] - m_ba * moment[1], m_bb * moment[1] - m_ba * moment[0])
        for h in (0, 1):
            rate[h] = rate[h] + accel[h] * scale
            step = rate[h] * h_s
            friction[h] = play_friction_scalar(friction[h], step, cfg.friction_stiffness_n_m_per_rad,
                                               cfg.friction_limit_n_m)
            theta[h] = theta[h] + step

    def _stop_moment(self, theta_rad: float) -> float:
        excess = abs(theta_rad) - self._limit_rad
        if excess <= 0.0:
            return 0.0
        self._flag(SimStatus.JOINT_LIMIT)
        return -math.copysign(_STOP_STIFFNESS_N_M_PER_RAD, theta_rad) * excess

    def plate_transform(self) -> np.ndarray:
        """Distal plate pose in the base frame, ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)`` (Eq 6.2), (4, 4)."""
        u_a, v_a, u_b, v_b = self.pose
        g = section_transform(np.array([u_b, u_a]), np.array([v_b, v_a]), self._half_m)
        return g[0] @ g[1]

    def _observation(self, status: SimStatus) -> Observation:
        inductance = self.inductance_table.inductances(*self.coil_pose)
        u_a, v_a, u_b, v_b = self.pose
        if not np.all(np.isfinite(inductance)):
            status |= SimStatus.OUT_OF_TABLE
        imu = self._imu.update(
            self._time_s, lambda: np.array(imu_rotation_vector(self.plate_transform()[:3, :3])), self.rng)
        mocap = self._mocap.update(self._time_s, lambda: self.plate_transform()[:3, 3].tolist(), self.rng)
        half, offset = self._half_m, self.config.geometry.bellows_offset_m
        (rv_b, rv_a), (ru_b, ru_a) = self._rate
        nan = math.nan
        return self._observation_of(
            status, inductance, np.array([half + offset * -v_a, half + offset * u_a, half + offset * v_b,
                                          half + offset * -u_b]),
            np.array([u_a, v_a, u_b, v_b, *imu, *mocap]),
            np.array([ru_a, rv_a, ru_b, rv_b, nan, nan, nan, nan, nan]),
        )
