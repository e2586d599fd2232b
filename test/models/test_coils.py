"""Tests of circular-coil inductances (seed Eqs 6.4-6.7, Fig 6.6)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special

from softinduct_ros.models import coils
from softinduct_ros.models.errors import ModelError

MU0 = 4e-7 * np.pi
R = 0.0245  # the seed's minor radius (m)


def _textbook_coaxial(r1: float, r2: float, d: float) -> float:
    """Maxwell's formula with scipy's parameter m = k^2 (independent of the module's R_D form)."""
    m = 4.0 * r1 * r2 / ((r1 + r2) ** 2 + d**2)
    k = np.sqrt(m)
    return MU0 * np.sqrt(r1 * r2) * ((2.0 / k - k) * special.ellipk(m) - 2.0 / k * special.ellipe(m))


@pytest.mark.parametrize(("r1", "r2", "d"), [(R, R, 0.00788), (R, 0.5 * R, 0.3 * R), (0.5, 0.5, 0.5)])
def test_coaxial_closed_form_equals_adaptive_neumann_integral(r1: float, r2: float, d: float) -> None:
    reference = coils.mutual_inductance_neumann([0, 0, 0], [0, 0, 1], r1, [0, 0, d], [0, 0, 1], r2)
    assert coils.coaxial_mutual_inductance(r1, r2, d) == pytest.approx(reference, rel=1e-6)


@pytest.mark.parametrize("d", [1e-3, 0.05, 0.5, 2.0])
def test_coaxial_closed_form_equals_textbook_elliptic_form(d: float) -> None:
    assert coils.coaxial_mutual_inductance(0.5, 0.3, d) == pytest.approx(_textbook_coaxial(0.5, 0.3, d), rel=1e-12)


def test_near_field_of_equal_loops_tends_to_log_formula() -> None:
    d = 1e-4 * R
    assert coils.coaxial_mutual_inductance(R, R, d) == pytest.approx(MU0 * R * (np.log(8 * R / d) - 2), rel=1e-6)


def test_far_field_tends_to_dipole_coupling_without_cancellation() -> None:
    d = 1e3 * R
    dipole = MU0 * np.pi * R**4 / (2.0 * d**3)
    assert coils.coaxial_mutual_inductance(R, R, d) == pytest.approx(dipole, rel=1e-5)


def test_fig_6_6_sensitivity_falls_about_two_orders_from_005_to_1_diameter() -> None:
    # Fig 6.6: dM/dh' of coaxial 1 m loops; §6.3.3: "decreases by approximately two orders of magnitude".
    def sensitivity(h: float) -> float:
        step = 1e-6
        return (coils.coaxial_mutual_inductance(0.5, 0.5, h + step)
                - coils.coaxial_mutual_inductance(0.5, 0.5, h - step)) / (2 * step)

    ratio = sensitivity(0.05) / sensitivity(1.0)
    assert sensitivity(0.05) < sensitivity(1.0) < 0.0
    assert 30.0 < ratio < 300.0


def test_self_inductance_matches_mutual_inductance_at_one_wire_radius() -> None:
    # Eq 6.5 is the surface-current self-inductance, i.e. the coaxial M at a distance of a.
    a = 1e-4 * R
    assert coils.coil_self_inductance(R, a) == pytest.approx(coils.coaxial_mutual_inductance(R, R, a), rel=1e-6)


def test_self_inductance_scales_with_turns_squared() -> None:
    assert coils.coil_self_inductance(R, 5.7e-4, 2) == pytest.approx(4 * coils.coil_self_inductance(R, 5.7e-4, 1))


def test_fast_path_equals_closed_form_for_coaxial_loops() -> None:
    fast = coils.mutual_inductance([0, 0, 0], [0, 0, 1], R, [0, 0, 0.002], [0, 0, 1], R)
    assert fast == pytest.approx(coils.coaxial_mutual_inductance(R, R, 0.002), rel=1e-12)


def test_fast_path_equals_adaptive_reference_for_tilted_offset_loops() -> None:
    args = ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], R, [0.004, -0.002, 0.008], [0.1, 0.05, 1.0], 0.9 * R)
    assert coils.mutual_inductance(*args) == pytest.approx(coils.mutual_inductance_neumann(*args), rel=1e-9)


def test_fast_path_is_reciprocal() -> None:
    loop_1 = ([0.01, 0.0, 0.0], [0.2, 0.0, 1.0], R)
    loop_2 = ([0.0, 0.01, 0.015], [0.0, -0.3, 1.0], 0.7 * R)
    assert coils.mutual_inductance(*loop_1, *loop_2) == pytest.approx(coils.mutual_inductance(*loop_2, *loop_1), rel=1e-12)


def test_reversing_a_normal_reverses_the_sign() -> None:
    forward = coils.mutual_inductance([0, 0, 0], [0, 0, 1], R, [0, 0, 0.01], [0, 0, 1], R)
    backward = coils.mutual_inductance([0, 0, 0], [0, 0, 1], R, [0, 0, 0.01], [0, 0, -1], R)
    assert backward == pytest.approx(-forward, rel=1e-12)


def test_fast_path_broadcasts_over_pairs() -> None:
    distances = np.array([0.005, 0.01, 0.05])
    centres = np.stack([np.zeros(3), np.zeros(3), distances], axis=-1)
    fast = coils.mutual_inductance(np.zeros(3), [0, 0, 1], R, centres, [0, 0, 1], R)
    np.testing.assert_allclose(fast, coils.coaxial_mutual_inductance(R, R, distances), rtol=1e-12)


def test_circuit_inductance_is_selfs_plus_twice_the_turn_weighted_mutuals() -> None:
    z = np.array([0.0, 0.008, 0.016])
    centres = np.stack([np.zeros(3), np.zeros(3), z], axis=-1)
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    turns = np.array([1, 2, 1])
    expected = np.sum(coils.coil_self_inductance(R, 5.7e-4, turns)) + 2 * sum(
        turns[i] * turns[j] * coils.coaxial_mutual_inductance(R, R, z[j] - z[i]) for i, j in [(0, 1), (0, 2), (1, 2)]
    )
    assert coils.circuit_inductance(centres, normals, np.full(3, R), turns, 5.7e-4) == pytest.approx(expected, rel=1e-12)


def test_inductance_matrix_is_symmetric_with_self_inductances_on_the_diagonal() -> None:
    centres = np.array([[0.0, 0.0, 0.0], [0.003, 0.0, 0.01], [0.0, 0.004, 0.02]])
    normals = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.0, 0.2, 1.0]])
    matrix = coils.inductance_matrix(centres, normals, np.full(3, R), [1, 2, 1], 5.7e-4)
    np.testing.assert_allclose(matrix, matrix.T, rtol=1e-12)
    np.testing.assert_allclose(np.diag(matrix), coils.coil_self_inductance(R, 5.7e-4, [1, 2, 1]))


def test_wire_thicker_than_coil_is_rejected() -> None:
    with pytest.raises(ModelError, match="below the coil radius"):
        coils.coil_self_inductance(R, 2 * R)


def test_zero_normal_is_rejected() -> None:
    with pytest.raises(ModelError, match="zero vector"):
        coils.mutual_inductance([0, 0, 0], [0, 0, 0], R, [0, 0, 0.01], [0, 0, 1], R)


def test_too_few_nodes_are_rejected() -> None:
    with pytest.raises(ModelError, match="at least 4"):
        coils.mutual_inductance([0, 0, 0], [0, 0, 1], R, [0, 0, 0.01], [0, 0, 1], R, n_nodes=2)
