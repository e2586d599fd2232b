"""Simulated muscle: force against the seed's Table 5.2 and the braid inductance L(l)."""

from __future__ import annotations

import numpy as np
import pytest

from softinduct_ros.models.mckibben import (
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    polynomial_force_n,
)
from softinduct_ros.sim.muscle import MuscleTables

#: Seed Ch V (§5.4): sensitivity of the revolute joint's actuator 1, H/m; Ch IV's prototype: 6.81e-8 H/mm.
SEED_SENSITIVITY_CH5_H_PER_M = 7.4e-5
SEED_SENSITIVITY_CH4_H_PER_M = 6.81e-5


def _fit_domain(rest_m: float) -> tuple[np.ndarray, np.ndarray]:
    pressure, epsilon = np.meshgrid(np.linspace(0.1e6, 0.31e6, 8), np.linspace(0.0, 0.2, 9))
    return pressure.ravel(), rest_m * (1.0 - epsilon.ravel())


def test_tension_matches_table_5_2_within_its_scatter(muscle_tables: MuscleTables) -> None:
    for row, poly in enumerate((ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)):
        pressure, length = _fit_domain(poly.extended_length_m)
        target = polynomial_force_n(poly, pressure, length)
        keep = target > 0.0
        tables = muscle_tables.table.values[0, row]
        grid = np.linspace(muscle_tables.table.start, muscle_tables.table.stop, tables.size)
        per_pa = np.interp(length, grid, tables)
        model = per_pa * np.maximum(pressure - muscle_tables.threshold_pa[row], 0.0)
        rms = np.sqrt(np.mean((model - target)[keep] ** 2))
        assert rms < 8.0, f"actuator {row + 1}: RMS {rms:.2f} N against Eq 5.5"


def test_muscle_cannot_push(muscle_tables: MuscleTables) -> None:
    lengths = np.array([0.26, 0.26])
    per_pa = muscle_tables.table(lengths)[0]
    assert np.all(muscle_tables.tension_n(per_pa, np.zeros(2), lengths) == 0.0)


def _braid_fit(muscle_tables: MuscleTables, low_m: float, high_m: float) -> tuple[float, float]:
    lengths = np.linspace(low_m, high_m, 40)
    inductance = np.array([muscle_tables.table(np.array([x, x]))[3, 0] for x in lengths])
    slope, offset = np.polyfit(lengths, inductance, 1)
    residual = inductance - (slope * lengths + offset)
    return float(slope), 1.0 - float(residual.var() / inductance.var())


def test_braid_inductance_is_near_linear_over_the_revolute_stroke(muscle_tables: MuscleTables) -> None:
    """Revolute stroke: contraction ratio 0.03-0.17 (+/-40 deg about the 10 % neutral state)."""
    _, r_squared = _braid_fit(muscle_tables, 0.29 * 0.83, 0.29 * 0.97)
    assert r_squared >= 0.999


def test_braid_inductance_rises_as_the_muscle_contracts(muscle_tables: MuscleTables) -> None:
    slope, _ = _braid_fit(muscle_tables, 0.2325, 0.29)
    assert slope < 0.0


def test_braid_sensitivity_is_within_15_percent_of_the_seed(muscle_tables: MuscleTables) -> None:
    """Issue 5: within 15 % of Ch V's 7.4e-8 H/mm, and of Ch IV's measured 6.81e-8 H/mm (Eq 4.2)."""
    slope, r_squared = _braid_fit(muscle_tables, 0.2325, 0.29)
    assert -slope == pytest.approx(SEED_SENSITIVITY_CH5_H_PER_M, rel=0.15)
    assert -slope == pytest.approx(SEED_SENSITIVITY_CH4_H_PER_M, rel=0.15)
    assert r_squared >= 0.999
