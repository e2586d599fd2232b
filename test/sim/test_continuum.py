"""Continuum bed (Ch V §5.3): constant-curvature lengths, signs, muscles and the open-loop hysteresis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models.mckibben import (
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    ForcePolynomial,
    polynomial_force_n,
)
from softinduct_ros.sim.continuum import SEED_CONTINUUM_MUSCLES, ContinuumManipulator
from softinduct_ros.sim.muscle import MuscleTables
from softinduct_ros.sim.protocols import Schedule, continuum_pressures_pa
from softinduct_ros.sim.runner import RunOptions, run

#: Table 5.4: R^2 of the linear pressure-angle fit over the calibration ramps.
SEED_LINEAR_FIT_R_SQUARED = 0.826
#: §5.3.2: P_base = 0.05 MPa "roughly" corresponds to the onset of actuator motion under no load.
SEED_BASE_PRESSURE_PA = 0.05e6
POLYNOMIALS = (ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)


@pytest.fixture(scope="module")
def continuum_tables() -> MuscleTables:
    return MuscleTables(SEED_CONTINUUM_MUSCLES)


@pytest.fixture
def bed(continuum_tables: MuscleTables) -> ContinuumManipulator:
    return ContinuumManipulator(seed=2, tables=continuum_tables)


def _tension_n(tables: MuscleTables, muscle: int, pressure_pa: float, length_m: float) -> float:
    return tables.constants[muscle].tension_n(tables.table.row_at(muscle, length_m)[0], pressure_pa, length_m)


@pytest.mark.parametrize("muscle", [0, 1])
def test_muscles_start_pulling_at_the_base_pressure_of_5_3_2(bed: ContinuumManipulator, muscle: int) -> None:
    straight_m = bed.config.spine_length_m
    assert _tension_n(bed.tables, muscle, SEED_BASE_PRESSURE_PA, straight_m) == 0.0
    assert _tension_n(bed.tables, muscle, SEED_BASE_PRESSURE_PA + 5e3, straight_m) > 0.0
    poly: ForcePolynomial = POLYNOMIALS[muscle]
    table_5_2_onset_pa = -poly.p00_n / poly.p10_n_per_pa  # Eq 5.5 at eps = 0: 46.9 / 48.1 kPa
    assert bed.tables.threshold_pa[muscle] == pytest.approx(table_5_2_onset_pa, abs=5e3)


@pytest.mark.parametrize("muscle", [0, 1])
def test_muscles_match_table_5_2_within_its_scatter(continuum_tables: MuscleTables, muscle: int) -> None:
    """Same domain and bound as the revolute bed's muscles (test_muscle.py)."""
    poly = POLYNOMIALS[muscle]
    pressure, epsilon = np.meshgrid(np.linspace(0.1e6, 0.31e6, 8), np.linspace(0.0, 0.2, 9))
    length = poly.extended_length_m * (1.0 - epsilon.ravel())
    target = polynomial_force_n(poly, pressure.ravel(), length)
    model = np.array([_tension_n(continuum_tables, muscle, p, x) for p, x in zip(pressure.ravel(), length)])
    keep = target > 0.0
    rms = np.sqrt(np.mean((model - target)[keep] ** 2))
    assert rms < 8.0, f"actuator {muscle + 1}: RMS {rms:.2f} N against Eq 5.5"


def test_tables_of_other_muscles_are_not_used(muscle_tables: MuscleTables, continuum_tables: MuscleTables) -> None:
    assert ContinuumManipulator(tables=continuum_tables).tables is continuum_tables
    assert ContinuumManipulator(tables=muscle_tables).tables.configs == SEED_CONTINUUM_MUSCLES


def test_lengths_follow_eq_5_10(bed: ContinuumManipulator) -> None:
    lengths = bed.muscle_lengths_m(0.5)
    s, r = bed.config.spine_length_m, bed.moment_arm_m
    assert 0.5 == pytest.approx(2.0 * (s - lengths[0]) / (2.0 * r))
    assert 0.5 == pytest.approx(2.0 * (lengths[1] - s) / (2.0 * r))


def test_pressure_on_muscle_1_bends_positive(bed: ContinuumManipulator) -> None:
    for _ in range(3000):
        observation = bed.step([0.15e6, 0.05e6], 1e-3)
    assert observation.truth("alpha") > math.radians(10.0)
    assert observation.actuator_length_m[0] < observation.actuator_length_m[1]


def test_open_loop_pressure_angle_relation_is_hysteretic_like_fig_5_15(bed: ContinuumManipulator) -> None:
    """One +/-0.1 MPa ramp cycle (Eq 5.12); the seed's linear fit had R^2 = 0.826 (Table 5.4)."""
    times = np.linspace(0.0, 80.0, 9)
    delta = 0.1e6 * np.array([0.0, 0.5, 1.0, 0.5, 0.0, -0.5, -1.0, -0.5, 0.0])
    result = run(bed, Schedule(times, continuum_pressures_pa(delta)),
                 RunOptions(step_s=2e-3, trace_period_s=0.1, duration_s=80.0))
    angle = np.degrees(result.trace.truth_position[:, 0])
    pressure = (result.trace.pressure_pa[:, 0] - result.trace.pressure_pa[:, 1]) / 1e6
    slope, offset = np.polyfit(pressure, angle, 1)
    r_squared = 1.0 - np.var(angle - (slope * pressure + offset)) / np.var(angle)
    assert 0.6 < r_squared < 0.95, f"R^2 = {r_squared:.3f} (seed {SEED_LINEAR_FIT_R_SQUARED})"
    assert 300.0 < slope < 900.0
