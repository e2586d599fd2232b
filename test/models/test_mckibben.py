"""McKibben force models: Eq 5.5 and its inverse, Eqs 5.2-5.3, the physical braid model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models import mckibben as mk
from softinduct_ros.models.errors import ModelError

POLYNOMIALS = [mk.ACTUATOR_1_FORCE_POLYNOMIAL, mk.ACTUATOR_2_FORCE_POLYNOMIAL]
PRESSURES_PA = np.linspace(0.0, 0.31e6, 32)[:, None]
# Contractions of the 29 cm muscle up to 20 % (Ch IV's stroke), where dF/dP > 0 for both fits.
LENGTHS_M = np.linspace(0.29, 0.232, 30)[None, :]


def test_table_5_2_coefficients_are_converted_from_mpa() -> None:
    poly = mk.ACTUATOR_1_FORCE_POLYNOMIAL
    assert poly.p10_n_per_pa == pytest.approx(518.76e-6, rel=1e-12)
    assert poly.p11_n_per_pa == pytest.approx(-1429.5e-6, rel=1e-12)
    assert mk.ACTUATOR_2_FORCE_POLYNOMIAL.p02_n == 494.79


def test_polynomial_force_follows_eq_5_5_in_seed_units() -> None:
    pressure_mpa, eps = 0.2, 0.1
    length = mk.SEED_ACTIVE_LENGTH_M * (1 - eps)
    expected = (
        -37.934
        + 788.98 * pressure_mpa
        - 200.03 * eps
        - 2503.7 * pressure_mpa * eps
        + (494.79 * eps**2)
    )
    force = mk.polynomial_force_n(mk.ACTUATOR_2_FORCE_POLYNOMIAL, pressure_mpa * 1e6, length)
    assert float(force) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("poly", POLYNOMIALS, ids=["actuator1", "actuator2"])
def test_pressure_for_force_round_trips_over_operating_range(poly: mk.ForcePolynomial) -> None:
    force = mk.polynomial_force_n(poly, PRESSURES_PA, LENGTHS_M)
    solution = mk.pressure_for_force_pa(poly, force, LENGTHS_M, max_pressure_pa=0.31e6 + 1e-6)
    assert np.all(solution.reachable)
    np.testing.assert_allclose(
        solution.pressure_pa,
        np.broadcast_to(PRESSURES_PA, force.shape),
        rtol=1e-9,
        atol=1e-9 * 0.31e6,
    )


def test_unreachable_force_is_flagged_and_saturated() -> None:
    poly = mk.ACTUATOR_1_FORCE_POLYNOMIAL
    top = float(mk.polynomial_force_n(poly, mk.SEED_MAX_PRESSURE_PA, 0.27))
    bottom = float(mk.polynomial_force_n(poly, 0.0, 0.27))
    solution = mk.pressure_for_force_pa(poly, [bottom - 1.0, top / 2, top + 1.0], 0.27)
    np.testing.assert_array_equal(solution.reachable, [False, True, False])
    assert solution.pressure_pa[0] == 0.0
    assert solution.pressure_pa[2] == mk.SEED_MAX_PRESSURE_PA


def test_no_solution_where_force_does_not_rise_with_pressure() -> None:
    poly = mk.ACTUATOR_1_FORCE_POLYNOMIAL
    eps_flat = -poly.p10_n_per_pa / poly.p11_n_per_pa  # 518.76 / 1429.5 = 0.363
    length = poly.extended_length_m * (1 - eps_flat - 0.05)
    solution = mk.pressure_for_force_pa(poly, 10.0, length)
    assert math.isnan(float(solution.pressure_pa))
    assert not bool(solution.reachable)


def test_checked_inverse_raises_on_unreachable_force() -> None:
    with pytest.raises(ModelError, match=r"force 500 N is unreachable at length 0.27 m"):
        mk.pressure_for_force_checked_pa(mk.ACTUATOR_1_FORCE_POLYNOMIAL, [50.0, 500.0], 0.27)


def test_checked_inverse_returns_pressures_when_reachable() -> None:
    poly = mk.ACTUATOR_2_FORCE_POLYNOMIAL
    force = mk.polynomial_force_n(poly, 0.2e6, 0.26)
    assert float(mk.pressure_for_force_checked_pa(poly, force, 0.26)) == pytest.approx(0.2e6)


def test_table_5_1_length_calibration_eq_5_2() -> None:
    contraction = mk.contraction_from_inductance_m(mk.ACTUATOR_2_CALIBRATION, 5e-6)
    assert float(contraction) == pytest.approx((-13.881 * 5 + 86.979) * 1e-3, rel=1e-12)


def test_table_5_1_connection_stiffness() -> None:
    assert mk.ACTUATOR_1_CALIBRATION.stiffness_n_per_m == pytest.approx(1 / 0.0547e-3)
    assert mk.ACTUATOR_2_CALIBRATION.compliance_m_per_n == pytest.approx(0.110e-3)


@pytest.mark.parametrize("cal", [mk.ACTUATOR_1_CALIBRATION, mk.ACTUATOR_2_CALIBRATION])
def test_eq_5_3_angle_round_trip(cal: mk.ActuatorCalibration) -> None:
    angles = np.radians(np.linspace(-30, 30, 7))
    x = mk.contraction_for_angle_m(cal, angles, 40.0)
    np.testing.assert_allclose(mk.angle_from_contraction_rad(cal, x, 40.0), angles, atol=1e-12)


def test_eq_5_3_stretch_signs() -> None:
    x1 = mk.contraction_for_angle_m(mk.ACTUATOR_1_CALIBRATION, 0.0, 10.0)
    x2 = mk.contraction_for_angle_m(mk.ACTUATOR_2_CALIBRATION, 0.0, 10.0)
    assert float(x1) == pytest.approx(10.0 * 0.0547e-3)
    assert float(x2) == pytest.approx(-10.0 * 0.110e-3)


def test_calibration_rejects_bad_stretch_sign() -> None:
    with pytest.raises(ModelError, match=r"stretch_sign must be \+1 or -1"):
        mk.ActuatorCalibration(1.0, 0.0, 1e-4, 0)


def test_seed_muscle_keeps_prototype_d0_and_angle() -> None:
    geometry = mk.SEED_MUSCLE_GEOMETRY
    assert geometry.d0_m == pytest.approx(0.34 / (3.375 * math.pi), rel=1e-12)
    assert geometry.rest_braid_angle_rad == pytest.approx(math.acos(0.30 / 0.34), rel=1e-12)


def test_physical_force_is_chou_hannaford_for_k_1() -> None:
    geometry = mk.SEED_MUSCLE_GEOMETRY
    length = 0.26
    cos_theta = length / geometry.fiber_length_m
    expected = math.pi / 4 * geometry.d0_m**2 * 2e5 * (3 * cos_theta**2 - 1)
    assert float(mk.physical_force_n(2e5, length, geometry)) == pytest.approx(expected, rel=1e-12)


def test_physical_force_rises_with_pressure() -> None:
    forces = mk.physical_force_n(np.linspace(0, 0.31e6, 20), 0.26, mk.SEED_MUSCLE_GEOMETRY)
    assert forces[0] == 0.0
    assert np.all(np.diff(forces) > 0)


def test_physical_force_falls_with_contraction() -> None:
    lengths = np.linspace(0.29, 0.20, 20)  # increasing contraction
    forces = mk.physical_force_n(0.2e6, lengths, mk.SEED_MUSCLE_GEOMETRY)
    assert np.all(np.diff(forces) < 0)


def test_physical_force_never_pushes() -> None:
    geometry = mk.SEED_MUSCLE_GEOMETRY
    locked = geometry.fiber_length_m / math.sqrt(3.0)  # braid angle 54.7 deg
    forces = mk.physical_force_n([[-1e5], [2e5]], [locked - 0.01, 0.25], geometry)
    np.testing.assert_array_equal(forces[0], 0.0)
    assert forces[1, 0] == 0.0
    assert forces[1, 1] > 0.0


def test_end_effect_lowers_force_under_contraction() -> None:
    ideal = mk.SEED_MUSCLE_GEOMETRY
    tapered = mk.McKibbenGeometry(ideal.fiber_length_m, ideal.turns, ideal.rest_length_m, 1.25)
    at_rest = [mk.physical_force_n(2e5, 0.29, g) for g in (ideal, tapered)]
    contracted = [mk.physical_force_n(2e5, 0.25, g) for g in (ideal, tapered)]
    assert float(at_rest[0]) == pytest.approx(float(at_rest[1]), rel=1e-12)
    assert float(contracted[1]) < float(contracted[0])


def test_physical_force_rejects_length_beyond_fiber() -> None:
    with pytest.raises(ModelError, match=r"exceeds the fiber length"):
        mk.physical_force_n(1e5, 0.4, mk.SEED_MUSCLE_GEOMETRY)


def test_geometry_rejects_rest_length_beyond_fiber() -> None:
    with pytest.raises(ModelError, match=r"rest_length_m = 0.4 m must be shorter"):
        mk.McKibbenGeometry(fiber_length_m=0.34, turns=3.375, rest_length_m=0.4)
