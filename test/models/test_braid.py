"""Smart Braid model (Ch III-IV) against the seed's scaling laws and prototype measurements."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from softinduct_ros.models import braid
from softinduct_ros.models.braid import BraidGeometry, BraidLayout, Wiring
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError
from softinduct_ros.models.filaments import Quadrature, branch_inductance_matrix, filament_paths

MU0 = 4e-7 * np.pi

# Seed prototype (§3.4.4): eta = 1, 8 fibers per family in series, b = 34 cm, 3.375 turns
# (D0 = 3.2 cm), conductor radius 0.42 mm, 22 AWG wire of 1.346 mm outer diameter.
PROTOTYPE = BraidGeometry(
    eta=1.0, b_beta_m=0.34, turns_0=3.375, fibers_per_family=8,
    wire_radius_m=0.42e-3, fiber_diameter_m=1.346e-3,
)
# Ch IV: 29 cm active length, contracted to 232.5 mm (57.5 mm, ~20 %), 2.96 -> 6.88 uH,
# l = -14.68e6 L + 333.628 mm (Eq 4.2), sensitivity 6.81e-8 H/mm.
EXTENDED_M, CONTRACTED_M = 0.29, 0.2325
SEED_L_EXTENDED_H, SEED_L_CONTRACTED_H = 2.96e-6, 6.88e-6
SEED_SENSITIVITY_H_PER_M = 1.0 / 14.68e6 * 1e3
STROKE_M = np.linspace(CONTRACTED_M, EXTENDED_M, 15)
# The seed's FastHenry2 convention (§3.4.1): both families on one cylinder, crossings not separated.
COINCIDENT = dataclasses.replace(PROTOTYPE, layout=BraidLayout.COINCIDENT)


@pytest.fixture(scope="module")
def stroke_table() -> np.ndarray:
    return braid.braid_inductance_table(PROTOTYPE, STROKE_M)


@pytest.fixture(scope="module")
def coincident_stroke_table() -> np.ndarray:
    return braid.braid_inductance_table(COINCIDENT, STROKE_M)


def _slope(table: np.ndarray) -> float:
    return float(np.polyfit(STROKE_M, table, 1)[0])


def _beta(length_m: float, geometry: BraidGeometry = PROTOTYPE) -> float:
    return float(braid.beta_for_length(geometry, length_m))


def test_prototype_d0_matches_seed() -> None:
    assert PROTOTYPE.d0_m == pytest.approx(0.032, rel=0.01)


def test_inductance_rises_monotonically_as_muscle_contracts(stroke_table: np.ndarray) -> None:
    assert np.all(np.diff(stroke_table) < 0.0)  # STROKE_M ascends, so L must descend


def test_inductance_roughly_doubles_over_twenty_percent_contraction(stroke_table: np.ndarray) -> None:
    assert 1.6 < stroke_table[0] / stroke_table[-1] < 2.6  # seed: 6.88 / 2.96 = 2.32


def test_absolute_inductance_within_half_of_seed_measurement(stroke_table: np.ndarray) -> None:
    """Model vs measurement on a real muscle (hose clamps, tapered ends, stranded wire)."""
    assert stroke_table[-1] == pytest.approx(SEED_L_EXTENDED_H, rel=0.5)
    assert stroke_table[0] == pytest.approx(SEED_L_CONTRACTED_H, rel=0.5)


def test_inductance_is_linear_in_length_over_the_seeds_stroke(stroke_table: np.ndarray) -> None:
    fit = np.polyval(np.polyfit(STROKE_M, stroke_table, 1), STROKE_M)
    r_squared = 1.0 - np.sum((stroke_table - fit) ** 2) / np.sum((stroke_table - stroke_table.mean()) ** 2)
    assert r_squared >= 0.999  # seed's calibration: R^2 = 0.9996


def test_sensitivity_within_fifteen_percent_of_seed(stroke_table: np.ndarray) -> None:
    assert -_slope(stroke_table) == pytest.approx(SEED_SENSITIVITY_H_PER_M, rel=0.15)


def test_crossing_distance_follows_the_layout() -> None:
    distances = {layout: dataclasses.replace(PROTOTYPE, layout=layout).crossing_distance_m for layout in BraidLayout}
    assert distances == {BraidLayout.WOVEN: 1.346e-3, BraidLayout.COINCIDENT: 0.0, BraidLayout.LAYERED: 0.0}


def test_unseparated_crossings_raise_the_sensitivity(
    stroke_table: np.ndarray, coincident_stroke_table: np.ndarray
) -> None:
    """Closer crossings cancel more of the opposite axial currents, most where the fibers run axially."""
    assert -_slope(coincident_stroke_table) > -_slope(stroke_table) * 1.05
    assert coincident_stroke_table[-1] < stroke_table[-1]


def test_coincident_sensitivity_within_fifteen_percent_of_seed(coincident_stroke_table: np.ndarray) -> None:
    assert -_slope(coincident_stroke_table) == pytest.approx(SEED_SENSITIVITY_H_PER_M, rel=0.15)


def _filaments_meeting_h(length_1_m: float, length_2_m: float, angle_rad: float) -> float:
    """Exact mutual inductance of two straight filaments from a common point (Grover, "filaments
    meeting at a point"): ``mu0 / 4 pi * 2 cos(e) [l atanh(m / (l + R)) + m atanh(l / (m + R))]``."""
    l1, l2 = length_1_m, length_2_m
    far = math.sqrt(l1**2 + l2**2 - 2.0 * l1 * l2 * math.cos(angle_rad))
    bracket = l1 * math.atanh(l2 / (l1 + far)) + l2 * math.atanh(l1 / (l2 + far))
    return MU0 / (4.0 * math.pi) * 2.0 * math.cos(angle_rad) * bracket


@pytest.mark.parametrize("arms_m", [(1e-3, 1e-3, 1e-3, 1e-3), (0.3e-3, 1.7e-3, 1.2e-3, 0.5e-3)])
def test_unseparated_crossing_kernel_is_finite_and_converges_to_the_exact_value(
    arms_m: tuple[float, float, float, float],
) -> None:
    """Two segments crossing at an angle with c = 0, split at the crossing into four meeting pairs."""
    back_1, ahead_1, back_2, ahead_2 = arms_m
    angle = 0.9
    u, v = np.array([1.0, 0.0, 0.0]), np.array([math.cos(angle), math.sin(angle), 0.0])
    paths = filament_paths([np.array([-back_1 * u, ahead_1 * u]), np.array([-back_2 * v, ahead_2 * v])], 0.1e-3, 0.0)
    exact = (_filaments_meeting_h(ahead_1, ahead_2, angle) + _filaments_meeting_h(back_1, back_2, angle)
             - _filaments_meeting_h(ahead_1, back_2, math.pi - angle)
             - _filaments_meeting_h(back_1, ahead_2, math.pi - angle))
    default = branch_inductance_matrix(paths)[0, 1]
    fine = branch_inductance_matrix(paths, quadrature=Quadrature(near_order=200))[0, 1]
    assert default == pytest.approx(exact, rel=0.05)
    assert fine == pytest.approx(exact, rel=5e-3)  # the log singularity: error ~ 1 / order


def test_coincident_inductance_converges_with_discretisation() -> None:
    """Crossing pairs are a few % off at the default quadrature (above); the braid total is not."""
    fine = dataclasses.replace(COINCIDENT, segments_per_turn=64, quadrature=Quadrature(near_order=64))
    beta = _beta(EXTENDED_M)
    assert braid.braid_inductance(COINCIDENT, beta) == pytest.approx(braid.braid_inductance(fine, beta), rel=3e-3)


def _helix_samples(
    radius_m: float, turns: float, length_m: float, start_rad: float, count: int
) -> tuple[np.ndarray, np.ndarray]:
    """Midpoints ``(count, 3)`` and element vectors ``(count, 3)`` of an analytic helix, base to top."""
    fraction = (np.arange(count) + 0.5) / count
    phase = start_rad + 2.0 * math.pi * turns * fraction
    rate = 2.0 * math.pi * turns / count
    points = np.column_stack([radius_m * np.cos(phase), radius_m * np.sin(phase), length_m * fraction])
    elements = np.column_stack(
        [-radius_m * rate * np.sin(phase), radius_m * rate * np.cos(phase), np.full(count, length_m / count)]
    )
    return points, elements


def _neumann_h(points_1: np.ndarray, elements_1: np.ndarray, points_2: np.ndarray, elements_2: np.ndarray) -> float:
    distance = np.linalg.norm(points_1[:, None, :] - points_2[None, :, :], axis=2)
    return MU0 / (4.0 * math.pi) * float(np.einsum("ij,ik,jk->", 1.0 / distance, elements_1, elements_2))


def _independent_coincident_braid_h(b_m: float, turns: float, length_m: float, m: int, radius_m: float) -> float:
    """Series inductance of an eta = 1 braid with c = 0 by a midpoint Neumann sum on analytic helices
    (element 0.3 a); self terms: axis against the wire surface (radial +-a, averaged) plus mu0 b / 8 pi."""
    diameter = b_m * math.sin(math.acos(length_m / b_m)) / (math.pi * turns)
    count = math.ceil(b_m / (0.3 * radius_m))
    starts = 2.0 * math.pi * np.arange(m) / m
    alphas = [_helix_samples(diameter / 2.0, turns, length_m, s, count) for s in starts]
    betas = []
    for start in starts:  # opposite hand, traversed top to base
        points, elements = _helix_samples(diameter / 2.0, -turns, length_m, start, count)
        betas.append((points[::-1], -elements[::-1]))
    wires = alphas + betas
    total = 0.0
    for row in (0, m):  # one alpha and one beta row, times m by rotation symmetry
        points, elements = wires[row]
        for column, (other_points, other_elements) in enumerate(wires):
            if column != row:
                total += m * _neumann_h(points, elements, other_points, other_elements)
                continue
            for sign in (1.0, -1.0):
                scale = np.array([1.0 + sign * 2.0 * radius_m / diameter] * 2 + [1.0])
                total += 0.5 * m * _neumann_h(points, elements, points * scale, elements * scale)
            total += m * MU0 / (8.0 * math.pi) * b_m
    return total


def test_coincident_inductance_matches_an_independent_neumann_sum() -> None:
    """A small braid (m = 2, 1.5 turns) by a separate code path; the woven crossing changes it by 0.5 %."""
    geometry = BraidGeometry(eta=1.0, b_beta_m=0.1, turns_0=1.5, fibers_per_family=2, wire_radius_m=0.25e-3,
                             layout=BraidLayout.COINCIDENT, segments_per_turn=64)
    beta = _beta(0.075, geometry)
    independent = _independent_coincident_braid_h(0.1, 1.5, 0.075, 2, 0.25e-3)
    coincident = braid.braid_inductance(geometry, beta)
    woven = braid.braid_inductance(dataclasses.replace(geometry, layout=BraidLayout.WOVEN), beta)
    assert coincident == pytest.approx(independent, rel=1e-3)
    assert abs(woven / independent - 1.0) > 3e-3


def test_local_sensitivity_matches_table_slope() -> None:
    middle = 0.5 * (EXTENDED_M + CONTRACTED_M)
    lengths = np.array([middle - 0.005, middle + 0.005])
    values = braid.braid_inductance_table(PROTOTYPE, lengths)
    local = braid.sensitivity_h_per_m(PROTOTYPE, _beta(middle))
    assert local == pytest.approx((values[1] - values[0]) / 0.01, rel=0.01)


def test_inductance_converges_with_segments_per_turn() -> None:
    def inductance(spt: int) -> float:
        geometry = dataclasses.replace(PROTOTYPE, segments_per_turn=spt)
        return braid.braid_inductance(geometry, _beta(EXTENDED_M))

    reference = inductance(64)
    assert abs(inductance(braid.DEFAULT_SEGMENTS_PER_TURN) / reference - 1.0) < 2e-3
    assert abs(inductance(32) / reference - 1.0) < 5e-4


@pytest.mark.parametrize("layout", list(BraidLayout))
def test_series_over_parallel_inductance_is_m_squared(layout: BraidLayout) -> None:
    series = dataclasses.replace(PROTOTYPE, layout=layout, segments_per_turn=8)
    parallel = dataclasses.replace(series, wiring=Wiring.PARALLEL)
    beta = _beta(EXTENDED_M)
    ratio = braid.braid_inductance(series, beta) / braid.braid_inductance(parallel, beta)
    assert ratio == pytest.approx(8**2, rel=1e-9)  # Eq 3.3


def test_series_over_parallel_resistance_is_m_squared() -> None:
    parallel = dataclasses.replace(PROTOTYPE, wiring=Wiring.PARALLEL)
    ratio = braid.braid_resistance_ohm(PROTOTYPE, 1e6) / braid.braid_resistance_ohm(parallel, 1e6)
    assert ratio == pytest.approx(64.0, rel=1e-12)  # Eqs 3.4-3.5


def test_dc_resistance_is_eq_3_4() -> None:
    expected = 8 * braid.COPPER_RESISTIVITY_OHM_M * 0.68 / (math.pi * 0.42e-3**2)
    assert braid.braid_resistance_ohm(PROTOTYPE) == pytest.approx(expected, rel=1e-12)


def test_circulant_fiber_matrix_equals_direct_computation() -> None:
    geometry = BraidGeometry(
        eta=0.8, b_beta_m=0.1, turns_0=1.0, fibers_per_family=3, wire_radius_m=0.3e-3,
        segments_per_turn=12,
    )
    beta = -0.6
    paths = braid.fiber_paths(geometry, beta)
    contact = np.where(np.repeat([0, 1], 3)[:, None] != np.repeat([0, 1], 3)[None, :], 0.9e-3, 0.0)
    direct = branch_inductance_matrix(filament_paths(paths, 0.3e-3, contact))
    assert braid.braid_branch_matrix(geometry, beta) == pytest.approx(direct, rel=1e-6)


def test_fibers_circle_the_axis_the_same_way() -> None:
    """Alpha up, beta down: azimuthal currents add (solenoid), axial currents cancel (Fig 4.1)."""
    paths = braid.fiber_paths(PROTOTYPE, _beta(EXTENDED_M))
    alpha, beta = paths[0], paths[8]
    def winding(p: np.ndarray) -> float:
        return float(np.sum(np.diff(np.unwrap(np.arctan2(p[:, 1], p[:, 0])))))
    assert winding(alpha) == pytest.approx(winding(beta), rel=1e-12)
    assert alpha[-1, 2] - alpha[0, 2] == pytest.approx(-(beta[-1, 2] - beta[0, 2]))


def test_solenoid_approximation_is_eq_4_1() -> None:
    theta = math.acos(EXTENDED_M / 0.34)
    diameter = 0.34 * math.sin(theta) / (3.375 * math.pi)
    expected = MU0 * (16 * 3.375) ** 2 * math.pi * diameter**2 / 4.0 / EXTENDED_M
    assert braid.solenoid_inductance_h(PROTOTYPE, -theta) == pytest.approx(expected, rel=1e-12)


def test_skin_effect_tends_to_eq_3_6() -> None:
    radius, frequency = 0.42e-3, 1e9
    delta = braid.skin_depth_m(frequency, braid.COPPER_RESISTIVITY_OHM_M)
    ratio, current_distribution = braid.wire_impedance_factors(radius, frequency, braid.COPPER_RESISTIVITY_OHM_M)
    assert ratio == pytest.approx(radius / (2.0 * delta), rel=0.01)
    assert current_distribution == pytest.approx(delta / radius, rel=0.05)


def test_wire_at_dc_has_uniform_current() -> None:
    assert braid.wire_impedance_factors(0.42e-3, 0.0, braid.COPPER_RESISTIVITY_OHM_M) == (1.0, 0.5)


def test_skin_depth_of_copper_at_30_hz_is_seeds_value() -> None:
    assert braid.skin_depth_m(30.0, braid.COPPER_RESISTIVITY_OHM_M) == pytest.approx(0.012, rel=0.02)


@pytest.mark.parametrize("wiring", list(Wiring))
def test_quality_factor_eq_3_7_equals_eq_3_8(wiring: Wiring) -> None:
    geometry = dataclasses.replace(PROTOTYPE, wiring=wiring, segments_per_turn=8)
    inductance = braid.braid_inductance(geometry, _beta(EXTENDED_M))
    direct = braid.quality_factor(inductance, braid.braid_resistance_ohm(geometry), 1e5)
    normalized = braid.normalized_quality_factor(geometry, braid.chi(geometry, inductance), 1e5)
    assert direct == pytest.approx(normalized, rel=1e-12)


def test_quality_factor_same_for_series_and_parallel() -> None:
    series = dataclasses.replace(PROTOTYPE, segments_per_turn=8)
    parallel = dataclasses.replace(series, wiring=Wiring.PARALLEL)
    q = [braid.braid_design(g, _beta(EXTENDED_M), frequency_hz=1e6).quality_factor for g in (series, parallel)]
    assert q[0] == pytest.approx(q[1], rel=1e-9)  # Eq 3.8


def test_design_resonance_is_consistent_with_its_inductance() -> None:
    geometry = dataclasses.replace(PROTOTYPE, segments_per_turn=8)
    design = braid.braid_design(geometry, _beta(EXTENDED_M), capacitance_f=390e-12)
    expected = 1.0 / (2.0 * math.pi * math.sqrt(design.inductance_h * 390e-12))
    assert design.resonant_frequency_hz == pytest.approx(expected, rel=1e-9)
    assert design.excitation_frequency_hz == design.resonant_frequency_hz


def test_table_matches_single_evaluations() -> None:
    geometry = dataclasses.replace(PROTOTYPE, segments_per_turn=8)
    table = braid.braid_inductance_table(geometry, [0.25, 0.28])
    assert table[1] == pytest.approx(braid.braid_inductance(geometry, _beta(0.28)), rel=1e-12)


def test_rejects_eta_above_one() -> None:
    with pytest.raises(ModelError, match="eta = 1.2 is outside"):
        dataclasses.replace(PROTOTYPE, eta=1.2)


def test_rejects_fiber_thinner_than_conductor() -> None:
    with pytest.raises(ModelError, match="less than the conductor diameter"):
        dataclasses.replace(PROTOTYPE, fiber_diameter_m=0.5e-3)


def test_rejects_fibers_that_do_not_fit() -> None:
    with pytest.raises(InfeasibleDesignError, match="Eqs 2.26-2.29"):
        braid.braid_state(PROTOTYPE, math.radians(-85.0))


def test_rejects_length_beyond_fiber_length() -> None:
    with pytest.raises(ModelError, match="outside"):
        braid.beta_for_length(PROTOTYPE, 0.35)


def test_rejects_capacitance_and_frequency_together() -> None:
    with pytest.raises(ModelError, match="not both"):
        braid.braid_design(PROTOTYPE, -0.5, capacitance_f=1e-10, frequency_hz=1e6)
