"""Continuum bed (Ch V §5.3): constant-curvature lengths, signs and the open-loop hysteresis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.sim.continuum import ContinuumManipulator
from softinduct_ros.sim.muscle import MuscleTables
from softinduct_ros.sim.protocols import Schedule, continuum_pressures_pa
from softinduct_ros.sim.runner import RunOptions, run

#: Table 5.4: R^2 of the linear pressure-angle fit over the calibration ramps.
SEED_LINEAR_FIT_R_SQUARED = 0.826


@pytest.fixture
def bed(muscle_tables: MuscleTables) -> ContinuumManipulator:
    return ContinuumManipulator(seed=2, tables=muscle_tables)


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
