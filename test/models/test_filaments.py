"""Filament (partial-inductance) model against independent closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special

from softinduct_ros.models.errors import ModelError
from softinduct_ros.models.filaments import (
    MU0_H_PER_M,
    Quadrature,
    branch_inductance_matrix,
    filament_paths,
    loop_inductance,
    network_inductance,
    segment_self_inductance,
)

MU0 = 4e-7 * np.pi


def _circle(radius_m: float, n_segments: int, z_m: float = 0.0) -> np.ndarray:
    phi = np.linspace(0.0, 2.0 * np.pi, n_segments + 1)
    points = np.column_stack([radius_m * np.cos(phi), radius_m * np.sin(phi), np.full_like(phi, z_m)])
    points[-1] = points[0]
    return points


def _coaxial_mutual(r1: float, r2: float, z: float) -> float:
    """Maxwell's coaxial-loop formula; scipy's ellipk/ellipe take the parameter m = k^2."""
    m = 4.0 * r1 * r2 / ((r1 + r2) ** 2 + z**2)
    k = np.sqrt(m)
    return MU0 * np.sqrt(r1 * r2) * ((2.0 / k - k) * special.ellipk(m) - 2.0 / k * special.ellipe(m))


def _nagaoka(radius: float, length: float) -> float:
    k2 = 4.0 * radius**2 / (4.0 * radius**2 + length**2)
    kp2 = 1.0 - k2
    big_k, big_e = special.ellipk(k2), special.ellipe(k2)
    return 4.0 / (3.0 * np.pi * np.sqrt(kp2)) * (kp2 / k2 * (big_k - big_e) + big_e - np.sqrt(k2))


def _helix(radius: float, turns: int, length: float, segments_per_turn: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, turns * segments_per_turn + 1)
    phi = 2.0 * np.pi * turns * t
    return np.column_stack([radius * np.cos(phi), radius * np.sin(phi), length * t])


def test_mu0_is_the_seeds_value() -> None:
    assert MU0_H_PER_M == pytest.approx(4e-7 * np.pi, rel=1e-15)


def test_circular_loop_matches_thin_wire_formula() -> None:
    radius, wire = 0.05, 1e-4
    exact = MU0 * radius * (np.log(8.0 * radius / wire) - 2.0 + 0.25)  # + 1/4: uniform current
    assert loop_inductance(_circle(radius, 256), wire) == pytest.approx(exact, rel=2e-4)


def test_circular_loop_error_falls_with_segments() -> None:
    radius, wire = 0.05, 1e-4
    exact = MU0 * radius * (np.log(8.0 * radius / wire) - 1.75)
    errors = [abs(loop_inductance(_circle(radius, n), wire) / exact - 1.0) for n in (32, 64, 128)]
    assert errors[0] > 3.0 * errors[1] > 9.0 * errors[2]  # second order in the segment length


def test_high_frequency_loop_drops_internal_term() -> None:
    radius, wire = 0.05, 1e-4
    exact = MU0 * radius * (np.log(8.0 * radius / wire) - 2.0)
    inductance = loop_inductance(_circle(radius, 256), wire, current_distribution=0.0)
    assert inductance == pytest.approx(exact, rel=2e-4)


def test_coaxial_loops_match_elliptic_integral_formula() -> None:
    paths = filament_paths([_circle(0.05, 128), _circle(0.03, 128, z_m=0.02)], 1e-4)
    matrix = branch_inductance_matrix(paths)
    assert matrix[0, 1] == pytest.approx(_coaxial_mutual(0.05, 0.03, 0.02), rel=1e-3)


def test_helix_matches_coaxial_ring_stack() -> None:
    radius, turns, length, wire = 0.01, 30, 0.075, 0.5e-3
    z = np.arange(turns) * length / turns
    rings = turns * MU0 * radius * (np.log(8.0 * radius / wire) - 1.75) + sum(
        _coaxial_mutual(radius, radius, abs(z[i] - z[j]))
        for i in range(turns) for j in range(turns) if i != j
    )
    helix = loop_inductance(_helix(radius, turns, length, 24), wire)
    assert helix == pytest.approx(rings, rel=1e-2)


def test_solenoid_near_nagaoka_current_sheet() -> None:
    """Wire chosen so that Rosa's correction A = 5/4 - ln(2 p / d) vanishes.

    What remains is Rosa's B (mutual-inductance correction, ~0.3 mu0 R N, about 2 % here) plus
    the helix pitch, so the discrete coil sits a few percent below the current sheet, and the
    long-solenoid formula (Eq 4.1) overestimates both.
    """
    radius, turns, length = 0.01, 30, 0.075
    wire = length / turns * np.exp(-1.25)
    long_solenoid = MU0 * turns**2 * np.pi * radius**2 / length
    sheet = _nagaoka(radius, length) * long_solenoid
    helix = loop_inductance(_helix(radius, turns, length, 24), wire)
    assert 0.96 * sheet < helix < sheet < long_solenoid


def test_filaments_meeting_at_a_point_match_grover() -> None:
    """Grover: M = mu0/(4 pi) cos(eps) 2 [l atanh(m/(l+R)) + m atanh(l/(m+R))]."""
    l_len, m_len, eps = 0.3, 0.2, np.radians(60.0)
    u, v = np.array([1.0, 0.0, 0.0]), np.array([np.cos(eps), np.sin(eps), 0.0])
    into = np.linspace(l_len * u, 0.0 * u, 5)  # current flows into the common point ...
    out = np.linspace(0.0 * v, m_len * v, 5)  # ... and out along the second filament
    matrix = branch_inductance_matrix(filament_paths([into, out], 1e-4))
    far = np.sqrt(l_len**2 + m_len**2 - 2.0 * l_len * m_len * np.cos(eps))
    grover = MU0 / (4.0 * np.pi) * 2.0 * (
        l_len * np.arctanh(m_len / (l_len + far)) + m_len * np.arctanh(l_len / (m_len + far))
    )
    assert matrix[0, 1] == pytest.approx(-np.cos(eps) * grover, rel=1e-3)


def test_straight_wire_split_in_segments_keeps_its_inductance() -> None:
    wire, length = 1e-3, 0.02
    points = np.column_stack([np.linspace(0.0, length, 11), np.zeros(11), np.zeros(11)])
    assert loop_inductance(points, wire) == pytest.approx(
        float(segment_self_inductance(length, wire)), rel=1e-5
    )


def test_long_segment_self_inductance_tends_to_eq_3_1() -> None:
    length, wire = 1.0, 1e-4
    eq_3_1 = MU0 * length / (2.0 * np.pi) * (np.log(2.0 * length / wire) - 1.0 + 0.25)
    assert float(segment_self_inductance(length, wire)) == pytest.approx(eq_3_1, rel=1e-4)


def test_contact_distance_raises_crossing_mutual() -> None:
    """Crossing wires drawn through each other, then held one contact distance apart."""
    a = np.array([[-0.01, 0.0, 0.0], [0.01, 0.0, 0.0]])
    b = np.array([[-0.01, -0.01, 0.0], [0.01, 0.01, 0.0]])
    touching = branch_inductance_matrix(filament_paths([a, b], 1e-4))[0, 1]
    apart = branch_inductance_matrix(filament_paths([a, b], 1e-4, contact_m=1e-3))[0, 1]
    lifted = b + np.array([0.0, 0.0, 1e-3])
    reference = branch_inductance_matrix(filament_paths([a, lifted], 1e-4))[0, 1]
    assert touching > apart == pytest.approx(reference, rel=0.05)


def test_series_network_is_matrix_sum() -> None:
    matrix = np.array([[2.0, 0.5], [0.5, 3.0]])
    assert network_inductance(matrix, [[0], [1]]) == pytest.approx(6.0)


def test_parallel_network_of_coupled_twins() -> None:
    matrix = np.array([[2.0, 0.5], [0.5, 2.0]])
    assert network_inductance(matrix, [[0, 1]]) == pytest.approx((2.0 + 0.5) / 2.0)


def test_network_rejects_branch_in_two_groups() -> None:
    with pytest.raises(ModelError, match="exactly one group"):
        network_inductance(np.eye(2), [[0, 1], [1]])


def test_paths_reject_repeated_point() -> None:
    with pytest.raises(ModelError, match="zero-length segment"):
        filament_paths([np.zeros((2, 3))], 1e-3)


def test_paths_reject_non_positive_radius() -> None:
    with pytest.raises(ModelError, match="wire radius must be > 0"):
        filament_paths([_circle(0.01, 8)], 0.0)


def test_quadrature_rejects_zero_order() -> None:
    with pytest.raises(ModelError, match="orders must be >= 1"):
        Quadrature(near_order=0)
