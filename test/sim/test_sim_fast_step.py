"""The beds' scalar per-step path against a slow reference built from the vectorised functions.

The beds step their few state variables with Python floats (numpy's per-call overhead on 2-4
element arrays dominated the step). The references below are the vectorised formulation of the
same physics, written with the public array functions (:func:`iso6358_mass_flow_kg_per_s`,
:func:`chamber_pressure_rate_pa_per_s`, :func:`play_friction`, :class:`UniformTable`,
:func:`planar_chain`, :func:`section_transform`, :func:`quantize`); with the same seed both must give the same
trajectory (relative to each quantity's scale: 1e-12), noise included.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from softinduct_ros.models.bellows import JointInductanceTable, section_transform
from softinduct_ros.sim.bellows_joint import BellowsJoint, imu_rotation_vector, planar_chain
from softinduct_ros.sim.continuum import ContinuumManipulator
from softinduct_ros.sim.friction import play_friction
from softinduct_ros.sim.instruments import InstrumentConfig, quantize
from softinduct_ros.sim.muscle import MuscleTables
from softinduct_ros.sim.plant import Observation
from softinduct_ros.sim.pneumatics import (
    ATMOSPHERE_PA,
    PneumaticConfig,
    chamber_pressure_rate_pa_per_s,
    iso6358_mass_flow_kg_per_s,
    measure_pressure_pa,
)
from softinduct_ros.sim.protocols import bellows_pressures_pa
from softinduct_ros.sim.revolute import RevoluteJoint

RELATIVE_TOLERANCE = 1e-12
FD_STEP_RAD = 1e-5
BELLOWS_SIGNS = np.array([[-1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])


class ReferenceInstrument:
    """Vectorised sample-and-hold instrument: noise, then :func:`quantize`."""

    def __init__(self, config: InstrumentConfig, size: int) -> None:
        self.config, self.reading, self.next_s = config, np.full(size, math.nan), 0.0

    def update(self, time_s: float, true_value: Callable[[], np.ndarray], rng: np.random.Generator) -> np.ndarray:
        if time_s + 1e-12 >= self.next_s:
            value = np.asarray(true_value(), dtype=float)
            noisy = value + self.config.noise_rms * rng.standard_normal(value.shape)
            self.reading = quantize(noisy, self.config.resolution) if self.config.resolution else noisy
            period = 1.0 / self.config.rate_hz
            self.next_s = max(self.next_s + period, time_s + 0.5 * period)
        return self.reading


class ReferencePneumatics:
    """Vectorised regulator + chamber channels (ISO 6358 flow, polytropic chamber)."""

    def __init__(self, config: PneumaticConfig, n: int) -> None:
        self.config, self.pressure, self.opening = config, np.zeros(n), np.zeros(n)

    def clip(self, command: np.ndarray) -> np.ndarray:
        return np.clip(np.where(np.isfinite(command), command, 0.0), 0.0, self.config.max_pressure_pa)

    def step(self, setpoint: np.ndarray, volume: np.ndarray, volume_rate: np.ndarray, dt: float) -> np.ndarray:
        cfg = self.config
        demand = np.clip((setpoint - self.pressure) / cfg.full_opening_error_pa, -1.0, 1.0)
        self.opening = self.opening + (demand - self.opening) * min(dt / cfg.valve_time_constant_s, 1.0)
        chamber = self.pressure + ATMOSPHERE_PA
        source = np.where(self.opening > 0.0, cfg.supply_pressure_pa + ATMOSPHERE_PA, ATMOSPHERE_PA)
        flow = iso6358_mass_flow_kg_per_s(source, chamber, cfg.sonic_conductance_m3_per_s_pa * np.abs(self.opening),
                                          cfg.critical_pressure_ratio, cfg.temperature_k)
        rate = chamber_pressure_rate_pa_per_s(chamber, volume + cfg.dead_volume_m3, volume_rate, flow,
                                              cfg.polytropic_index, cfg.temperature_k)
        ceiling = min(cfg.relief_pressure_pa, cfg.supply_pressure_pa)
        self.pressure = np.clip(self.pressure + rate * dt, -0.5 * ATMOSPHERE_PA, ceiling)
        return self.pressure

    def measure(self, rng: np.random.Generator) -> np.ndarray:
        return measure_pressure_pa(self.pressure, self.config.transducer_noise_rms_pa,
                                   self.config.transducer_range_pa, rng)


class ReferenceRevolute:
    """Eqs 5.1/5.3 with vectorised muscle tables (see :mod:`softinduct_ros.sim.revolute`)."""

    def __init__(self, bed: RevoluteJoint, seed: int) -> None:
        self.cfg, self.t = bed.config, bed.tables
        self.pneumatics = ReferencePneumatics(self.cfg.pneumatics, 2)
        self.rng, self.encoder = np.random.default_rng(seed), ReferenceInstrument(self.cfg.encoder, 1)
        self.alpha = self.omega = 0.0
        self.length, self.rate, self.friction = self.t.rest_length_m.copy(), np.zeros(2), np.zeros(2)
        self.load = 0.0

    def cable(self) -> np.ndarray:
        r_alpha = self.cfg.pulley_radius_m * self.alpha
        neutral = self.cfg.neutral_lengths_m
        stretch = np.array([neutral[0] - self.length[0] - r_alpha, r_alpha - (self.length[1] - neutral[1])])
        return (1.0 / np.asarray(self.cfg.compliance_m_per_n)) * np.maximum(stretch, 0.0)

    def substep(self, setpoint: np.ndarray, h: float) -> None:
        t, cfg = self.t, self.cfg
        force_per_pa, volume, slope, _ = t.table(self.length)
        pressure = self.pneumatics.step(setpoint, volume, slope * self.rate, h)
        muscle = t.tension_n(force_per_pa, pressure, self.length)
        cable = self.cable()
        accel = (cable - muscle - t.damping_n_s_per_m * self.rate - self.friction) / t.end_mass_kg
        self.rate = self.rate + accel * h
        torque = cfg.pulley_radius_m * (cable[0] - cable[1]) - cfg.damping_n_m_s * self.omega + self.load
        self.omega += torque / cfg.inertia_kg_m2 * h
        step = self.rate * h
        self.friction = play_friction(self.friction, step, t.friction_stiffness_n_per_m, t.friction_limit_n(muscle))
        self.length = np.clip(self.length + step, *t.length_range_m)
        self.alpha += self.omega * h

    def record(self, time_s: float) -> dict[str, np.ndarray]:
        encoder = self.encoder.update(time_s, lambda: np.array([self.alpha]), self.rng)
        return {"inductance": self.t.table(self.length)[3], "pressure": self.pneumatics.measure(self.rng),
                "true_pressure": self.pneumatics.pressure.copy(), "length": self.length.copy(),
                "truth": np.array([self.alpha, encoder[0], *self.cable()]), "velocity": np.array([self.omega])}


class ReferenceContinuum:
    """Eq 5.10 bending with vectorised muscle tables (see :mod:`softinduct_ros.sim.continuum`)."""

    def __init__(self, bed: ContinuumManipulator, seed: int) -> None:
        self.cfg, self.t, self.arm = bed.config, bed.tables, bed.moment_arm_m
        self.pneumatics = ReferencePneumatics(self.cfg.pneumatics, 2)
        self.rng, self.camera = np.random.default_rng(seed), ReferenceInstrument(self.cfg.camera, 1)
        self.alpha = self.omega = self.friction = 0.0

    def lengths(self) -> np.ndarray:
        return self.cfg.spine_length_m + self.arm * self.alpha * np.array([-1.0, 1.0])

    def substep(self, setpoint: np.ndarray, h: float) -> None:
        cfg, lengths = self.cfg, self.lengths()
        force_per_pa, volume, slope, _ = self.t.table(lengths)
        pressure = self.pneumatics.step(setpoint, volume, slope * (self.arm * self.omega * np.array([-1.0, 1.0])), h)
        tension = self.t.tension_n(force_per_pa, pressure, lengths)
        moment = self.arm * (tension[0] - tension[1]) - cfg.spine_stiffness_n_m_per_rad * self.alpha
        moment -= cfg.damping_n_m_s * self.omega + self.friction
        self.omega += moment / cfg.tip_inertia_kg_m2 * h
        step = self.omega * h
        limit = cfg.friction_coefficient * self.arm * tension.sum() + cfg.friction_floor_n_m
        self.friction = float(play_friction(self.friction, step, cfg.friction_stiffness_n_m_per_rad, limit))
        self.alpha += step

    def record(self, time_s: float) -> dict[str, np.ndarray]:
        camera = self.camera.update(time_s, lambda: np.array([self.alpha]), self.rng)
        return {"inductance": self.t.table(self.lengths())[3], "pressure": self.pneumatics.measure(self.rng),
                "true_pressure": self.pneumatics.pressure.copy(), "length": self.lengths(),
                "truth": np.array([self.alpha, camera[0]]), "velocity": np.array([self.omega])}


class ReferenceBellows:
    """Ch VI joint: planar two-link chains by finite differences, vectorised over planes and halves."""

    def __init__(self, bed: BellowsJoint, seed: int) -> None:
        self.cfg, self.table, self.half = bed.config, bed.inductance_table, bed.config.geometry.cable_length_m / 2.0
        self.pneumatics = ReferencePneumatics(self.cfg.pneumatics, 4)
        self.rng = np.random.default_rng(seed)
        self.imu, self.mocap = ReferenceInstrument(self.cfg.imu, 2), ReferenceInstrument(self.cfg.motion_capture, 3)
        self.theta, self.rate, self.friction = np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 2))
        self.end_mass = self.lateral = 0.0

    def external(self) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.cfg
        offsets = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]) * FD_STEP_RAD
        points = self.theta[:, None, :] + offsets[None, :, :]
        chain = planar_chain(points[..., 0], points[..., 1], self.half, cfg.arm_length_m)
        potential = -9.81 * (cfg.plate_mass_kg * chain[1] + cfg.arm_mass_kg * chain[3] + self.end_mass * chain[5])
        potential[0] -= self.lateral * chain[0, 0]
        scale = 0.5 / FD_STEP_RAD
        force = -scale * np.stack([potential[:, 0] - potential[:, 1], potential[:, 2] - potential[:, 3]], axis=-1)
        jac_b, jac_a = scale * (chain[:, :, 0] - chain[:, :, 1]), scale * (chain[:, :, 2] - chain[:, :, 3])
        weights = np.repeat([cfg.plate_mass_kg, cfg.arm_mass_kg, self.end_mass], 2)[:, None]
        mass = np.stack([(weights * jac_b * jac_b).sum(0), (weights * jac_b * jac_a).sum(0),
                         (weights * jac_a * jac_a).sum(0)]) + cfg.arm_mass_kg * cfg.arm_length_m**2 / 12.0
        mass[0::2] += cfg.half_inertia_kg_m2
        return force, mass

    def substep(self, setpoint: np.ndarray, h: float) -> None:
        cfg, area, offset = self.cfg, self.cfg.effective_area_m2, self.cfg.geometry.bellows_offset_m
        volume = area * (2.0 * self.half + offset * (self.theta.sum(axis=1) @ BELLOWS_SIGNS))
        p = self.pneumatics.step(setpoint, volume, area * offset * (self.rate.sum(axis=1) @ BELLOWS_SIGNS), h)
        drive = offset * area * np.array([[p[2] - p[0]], [p[1] - p[3]]])
        common = np.array([[p[0] + p[2]], [p[1] + p[3]]]) * 0.5
        stiffness = cfg.reference_stiffness_n_m_per_rad * np.maximum(
            1.0 + cfg.stiffness_pressure_gain_per_pa * (common - cfg.base_pressure_pa), 0.2)
        external, (m_bb, m_ba, m_aa) = self.external()
        moment = drive - stiffness * self.theta - cfg.damping_n_m_s * self.rate - self.friction + external
        accel = np.stack([m_aa * moment[:, 0] - m_ba * moment[:, 1], m_bb * moment[:, 1] - m_ba * moment[:, 0]], -1)
        self.rate = self.rate + accel * (h / (m_bb * m_aa - m_ba * m_ba))[:, None]
        step = self.rate * h
        self.friction = play_friction(self.friction, step, cfg.friction_stiffness_n_m_per_rad, cfg.friction_limit_n_m)
        self.theta = self.theta + step

    def plate(self) -> np.ndarray:
        (v_b, v_a), (u_b, u_a) = self.theta
        g = section_transform(np.array([u_b, u_a]), np.array([v_b, v_a]), self.half)
        return g[0] @ g[1]

    def record(self, time_s: float) -> dict[str, np.ndarray]:
        (v_b, v_a), (u_b, u_a) = self.theta
        imu = self.imu.update(time_s, lambda: np.array(imu_rotation_vector(self.plate()[:3, :3])), self.rng)
        mocap = self.mocap.update(time_s, lambda: self.plate()[:3, 3], self.rng)
        lengths = self.half + self.cfg.geometry.bellows_offset_m * (self.theta.T @ BELLOWS_SIGNS)
        return {"inductance": self.table.inductances(u_a, v_a, u_b, v_b), "pressure": self.pneumatics.measure(self.rng),
                "true_pressure": self.pneumatics.pressure.copy(), "length": np.r_[lengths[1, :2], lengths[0, 2:]],
                "truth": np.r_[u_a, v_a, u_b, v_b, imu, mocap], "velocity": self.rate[[1, 0, 1, 0], [1, 1, 0, 0]]}


def _observed(observation: Observation, n_velocity: int) -> dict[str, np.ndarray]:
    return {"inductance": observation.coil_inductance_h, "pressure": observation.pressure_pa,
            "true_pressure": observation.true_pressure_pa, "length": observation.actuator_length_m,
            "truth": observation.truth_position, "velocity": observation.truth_velocity[:n_velocity]}


def _compare(bed: object, reference: object, commands: list[tuple[int, np.ndarray]], n_velocity: int,
             set_load: Callable[[int], None] | None = None) -> None:
    """Step both with ``commands`` (steps, command) at 1 ms and compare every recorded quantity."""
    ours: list[dict[str, np.ndarray]] = []
    theirs: list[dict[str, np.ndarray]] = []
    k = 0
    for steps, command in commands:
        for _ in range(steps):
            if set_load is not None:
                set_load(k)
            observation = bed.step(command, 1e-3)
            reference.substep(reference.pneumatics.clip(command), 1e-3)
            ours.append(_observed(observation, n_velocity))
            theirs.append(reference.record(observation.time_s))
            k += 1
    for key in ours[0]:
        a, b = np.array([row[key] for row in ours]), np.array([row[key] for row in theirs])
        scale = np.nanmax(np.abs(b), axis=0)
        assert np.all(scale > 0.0), key
        np.testing.assert_allclose(a / scale, b / scale, rtol=0.0, atol=RELATIVE_TOLERANCE, err_msg=key)


def test_revolute_step_matches_the_vectorised_reference(muscle_tables: MuscleTables) -> None:
    bed = RevoluteJoint(seed=5, tables=muscle_tables)
    reference = ReferenceRevolute(bed, seed=5)

    def load(k: int) -> None:
        if k == 600:
            bed.set_load(load_torque_n_m=0.65)
            reference.load = 0.65

    commands = [(300, np.array([0.25e6, 0.12e6])), (300, np.array([0.05e6, 0.3e6])),
                (300, np.array([0.2e6, 0.2e6])), (200, np.array([0.0, 0.0])), (100, np.array([1e6, math.nan]))]
    _compare(bed, reference, commands, 1, load)


def test_continuum_step_matches_the_vectorised_reference(muscle_tables: MuscleTables) -> None:
    bed = ContinuumManipulator(seed=6, tables=muscle_tables)
    commands = [(400, np.array([0.15e6, 0.05e6])), (400, np.array([0.05e6, 0.18e6])), (300, np.array([0.1e6, 0.1e6]))]
    _compare(bed, ReferenceContinuum(bed, seed=6), commands, 1)


@pytest.mark.parametrize(("end_mass_kg", "lateral_force_n"), [(0.0, 0.0), (9.0, 60.0)])
def test_bellows_step_matches_the_vectorised_reference(
    bellows_table: JointInductanceTable, end_mass_kg: float, lateral_force_n: float
) -> None:
    bed = BellowsJoint(seed=7, inductance_table=bellows_table)
    bed.set_load(end_mass_kg=end_mass_kg, lateral_force_n=lateral_force_n)
    reference = ReferenceBellows(bed, seed=7)
    reference.end_mass, reference.lateral = end_mass_kg, lateral_force_n
    commands = [(300, bellows_pressures_pa(0.04e6, -0.03e6)), (300, bellows_pressures_pa(-0.05e6, 0.02e6)),
                (200, bellows_pressures_pa(0.0, 0.0))]
    _compare(bed, reference, commands, 4)
