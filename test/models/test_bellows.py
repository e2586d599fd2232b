"""Tests of the bellows-joint coil circuits (seed §6.2-6.3, Tables 6.1-6.2)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from scipy import integrate

from softinduct_ros.models import bellows, coils
from softinduct_ros.models.bellows import SEED_JOINT, Half
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

CIRCUIT = SEED_JOINT.circuit(Half.DISTAL)
H = SEED_JOINT.cable_length_m


def _seed_grid(theta_max_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """§6.3.2: 22 phi in [0, 343.64] deg x 12 theta in [0, theta_max], theta = 0 once; returns (u, v)."""
    phi, theta = np.meshgrid(np.deg2rad(np.linspace(0.0, 343.64, 22)), np.linspace(0.0, theta_max_rad, 12)[1:])
    phi, theta = np.r_[0.0, phi.ravel()], np.r_[0.0, theta.ravel()]
    return -theta * np.sin(phi), theta * np.cos(phi)


def _design_matrix(x: np.ndarray) -> np.ndarray:
    """4th-order polynomial terms (total degree <= 4) of standardised columns of ``x`` (k, 1 or 2)."""
    x = (x - x.mean(axis=0)) / x.std(axis=0)
    if x.shape[1] == 1:
        return np.stack([x[:, 0] ** i for i in range(5)], axis=-1)
    return np.stack([x[:, 0] ** i * x[:, 1] ** j for i in range(5) for j in range(5 - i)], axis=-1)


def _fit_rmse_deg(x: np.ndarray, y: np.ndarray) -> float:
    design = _design_matrix(x)
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    return float(np.rad2deg(np.sqrt(np.mean((y - design @ coefficients) ** 2))))


@pytest.fixture(scope="module")
def seed_model_grid() -> dict[str, np.ndarray]:
    """L_1a..L_4a over the seed's grid. theta is the bend of the whole joint at uniform curvature,
    0-90 deg, i.e. 0-45 deg per half (a half bent 90 deg would make its coils cross)."""
    u, v = _seed_grid(np.pi / 4)
    values = {f"L{i}": bellows.bent_circuit_inductance(CIRCUIT, u, v, bellows.bellows_azimuth_rad(i)) for i in range(1, 5)}
    return {"u": u, "v": v, **values}


# Table 6.1 RMSE (deg) of the seed's model regressions of v_a.
@pytest.mark.parametrize(("regressors", "seed_rmse_deg", "tolerance_deg"), [
    (("L1",), 0.323, 0.1), (("L1-L3",), 0.149, 0.05), (("L1", "L2"), 0.029, 0.01),
])
def test_table_6_1_polynomial_fit_rmse(seed_model_grid: dict, regressors: tuple, seed_rmse_deg: float,
                                       tolerance_deg: float) -> None:
    g = seed_model_grid
    columns = [g["L1"] - g["L3"] if name == "L1-L3" else g[name] for name in regressors]
    rmse = _fit_rmse_deg(np.stack(columns, axis=-1), g["v"])
    assert rmse == pytest.approx(seed_rmse_deg, abs=tolerance_deg)


def test_two_adjacent_sensors_fit_an_order_of_magnitude_better(seed_model_grid: dict) -> None:
    g = seed_model_grid
    single = _fit_rmse_deg(g["L1"][:, None], g["v"])
    assert _fit_rmse_deg(np.stack([g["L1"], g["L2"]], axis=-1), g["v"]) < single / 5.0


def _straight_by_closed_form(circuit: bellows.BellowsCircuit) -> float:
    """Straight circuit from coaxial closed forms (independent of the trapezoid path)."""
    turns = np.array(circuit.turns)
    gaps = np.abs(circuit.coil_arcs_m[:, None] - circuit.coil_arcs_m[None, :])
    mutual = coils.coaxial_mutual_inductance(circuit.coil_radius_m, circuit.coil_radius_m, gaps)
    np.fill_diagonal(mutual, 0.0)
    selfs = coils.coil_self_inductance(circuit.coil_radius_m, circuit.wire_radius_m, turns)
    return float(np.sum(selfs) + turns @ mutual @ turns)


def test_straight_circuit_equals_coaxial_closed_form_sum() -> None:
    expected = _straight_by_closed_form(CIRCUIT)
    assert bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.0) == pytest.approx(expected, rel=1e-12)


def test_straight_circuit_resonates_within_ldc1614_range_with_the_seed_tank() -> None:
    # §6.2: 100 pF tank on an LDC1614 (sensor 1 kHz-10 MHz, DESIGN §5).
    inductance = float(bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.0))
    frequency = 1.0 / (2 * np.pi * np.sqrt(inductance * 100e-12))
    assert 1e3 < frequency < 10e6


def test_straight_joint_gives_four_equal_inductances() -> None:
    values = bellows.joint_inductances(bellows.JointPose(0.0, 0.0, 0.0, 0.0))
    np.testing.assert_allclose(values, values[0], rtol=1e-12)


def test_bending_towards_bellows_1_raises_l1_and_lowers_l3() -> None:
    straight = bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.0)
    l1 = bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.3, bellows.bellows_azimuth_rad(1))
    l3 = bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.3, bellows.bellows_azimuth_rad(3))
    assert l1 > straight > l3


def test_perpendicular_bellows_see_equal_inductance_even_in_the_bend() -> None:
    # Bending towards bellows 1 (phi = 0): mirror symmetry gives L2 = L4, and L2(theta) = L2(-theta).
    values = [bellows.bent_circuit_inductance(CIRCUIT, 0.0, v, bellows.bellows_azimuth_rad(i))
              for v, i in [(0.3, 2), (0.3, 4), (-0.3, 2)]]
    np.testing.assert_allclose(values, values[0], rtol=1e-12)


def test_perpendicular_bellows_change_only_at_second_order() -> None:
    _, sensitivity = bellows.bend_inductance_and_sensitivity(CIRCUIT, 0.0, np.pi / 2)
    _, along = bellows.bend_inductance_and_sensitivity(CIRCUIT, 0.0, 0.0)
    assert abs(sensitivity) < 1e-6 * along


def test_inductance_of_the_distal_half_ignores_the_proximal_half() -> None:
    a = bellows.joint_inductances(bellows.JointPose(0.2, 0.1, 0.0, 0.0))
    b = bellows.joint_inductances(bellows.JointPose(0.2, 0.1, -0.4, 0.3))
    np.testing.assert_allclose(a[:2], b[:2], rtol=1e-12)


def test_fast_path_equals_adaptive_reference_on_a_strongly_bent_circuit() -> None:
    centres, normals = bellows.bent_coil_loops(CIRCUIT, 0.3, 0.6)
    r = CIRCUIT.coil_radius_m
    for i, j in [(0, 1), (0, 11)]:
        reference = coils.mutual_inductance_neumann(centres[i], normals[i], r, centres[j], normals[j], r)
        fast = coils.mutual_inductance(centres[i], normals[i], r, centres[j], normals[j], r)
        assert fast == pytest.approx(reference, rel=1e-9)


def test_section_transform_puts_the_end_on_the_bend_circle() -> None:
    theta, length = 0.7, 0.1
    g = bellows.section_transform(0.0, theta, length)
    radius = length / theta
    np.testing.assert_allclose(g[:3, 3], [radius * (1 - np.cos(theta)), 0.0, radius * np.sin(theta)], atol=1e-15)
    np.testing.assert_allclose(g[:3, :3] @ g[:3, :3].T, np.eye(3), atol=1e-15)


def test_straight_section_transform_is_a_pure_translation() -> None:
    np.testing.assert_allclose(bellows.section_transform(0.0, 0.0, 0.2), [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]])


def test_coil_spacing_follows_the_bellows_length_of_eq_6_3() -> None:
    v = 0.4
    centres, _ = bellows.bent_coil_loops(CIRCUIT, 0.0, v)
    span_angle = v * (CIRCUIT.coil_arcs_m[-1] - CIRCUIT.coil_arcs_m[0]) / CIRCUIT.section_length_m
    bellows_radius = CIRCUIT.section_length_m / v - CIRCUIT.bellows_offset_m
    chord = 2 * bellows_radius * np.sin(span_angle / 2)
    assert np.linalg.norm(centres[-1] - centres[0]) == pytest.approx(chord, rel=1e-12)
    l1 = bellows.bellows_lengths(0.0, v, CIRCUIT.section_length_m, CIRCUIT.bellows_offset_m)[0]
    assert l1 == pytest.approx(bellows_radius * v, rel=1e-12)


def test_cantilever_keeps_the_cable_length_and_guides_the_tip() -> None:
    span = bellows.cantilever_span(0.02, H)
    arc, _ = integrate.quad(lambda z: np.sqrt(1 + (6 * 0.02 * z * (span - z) / span**3) ** 2), 0.0, span)
    positions, rotations = bellows.cantilever_frames(0.02, H, [H])
    assert arc == pytest.approx(H, rel=1e-12)
    np.testing.assert_allclose(positions[0], [0.02, 0.0, span], atol=1e-12)
    np.testing.assert_allclose(rotations[0], np.eye(3), atol=1e-12)


def test_zero_lateral_displacement_is_the_straight_circuit() -> None:
    straight = bellows.bent_circuit_inductance(CIRCUIT, 0.0, 0.0)
    assert bellows.cantilever_circuit_inductance(CIRCUIT, 0.0, H, H / 2) == pytest.approx(straight, rel=1e-12)


def _lateral_estimate_errors(n_circuits: int) -> tuple[float, float, float]:
    """§6.3.4: per-circuit v = f(L_1) calibrated on constant curvature, applied to d = 2 cm (Eq 6.13).

    Returns the errors of the composed estimate (d in mm, l in mm, theta in deg).
    """
    p, d = SEED_JOINT.pitch_m, 0.02
    layout = {1: [(0, 25)], 2: [(0, 12), (13, 12)], 3: [(0, 8), (8, 9), (17, 8)]}[n_circuits]
    edges = {1: [0.0, H], 2: [0.0, H / 2, H], 3: [0.0, 8 * p, 17 * p, H]}[n_circuits]
    transform, theta = np.eye(4), 0.0
    for (first, count), start, end in zip(layout, edges[:-1], edges[1:], strict=True):
        circuit = bellows.BellowsCircuit(CIRCUIT.coil_radius_m, p, bellows.seed_turns(count), CIRCUIT.wire_radius_m,
                                         CIRCUIT.bellows_offset_m, end - start, (first + 0.5) * p - start)
        u, v = _seed_grid(np.pi / 2 * (end - start) / H)
        calibration = bellows.bent_circuit_inductance(circuit, u, v)
        mean, scale = calibration.mean(), calibration.std()
        coefficients = np.polynomial.polynomial.polyfit((calibration - mean) / scale, v, 4)
        measured = bellows.cantilever_circuit_inductance(circuit, d, H, start)
        v_k = np.polynomial.polynomial.polyval((measured - mean) / scale, coefficients)
        transform, theta = transform @ bellows.section_transform(0.0, v_k, end - start), theta + v_k
    span = bellows.cantilever_span(d, H)
    return (transform[0, 3] - d) * 1e3, (transform[2, 3] - span) * 1e3, float(np.rad2deg(theta))


@pytest.fixture(scope="module")
def lateral_errors() -> Callable[[int], tuple[float, float, float]]:
    cache: dict[int, tuple[float, float, float]] = {}
    return lambda n: cache.setdefault(n, _lateral_estimate_errors(n))


# Table 6.2: errors (d mm, l mm, theta deg) for 1, 2, 3 circuits.
@pytest.mark.parametrize(("n_circuits", "seed_errors"), [
    (1, (-21.01, 1.22, 0.59)), (2, (-4.88, 0.46, -0.31)), (3, (-2.16, 0.22, -0.42)),
])
def test_table_6_2_lateral_displacement_errors(lateral_errors: Callable, n_circuits: int, seed_errors: tuple) -> None:
    d_err, l_err, theta_err = lateral_errors(n_circuits)
    assert d_err == pytest.approx(seed_errors[0], abs=3.0)
    assert l_err == pytest.approx(seed_errors[1], abs=0.1)
    assert theta_err == pytest.approx(seed_errors[2], abs=0.15)


@pytest.fixture(scope="module")
def small_table() -> bellows.JointInductanceTable:
    return bellows.JointInductanceTable(n_grid=21)


def test_table_path_matches_fast_path_for_every_channel(small_table: bellows.JointInductanceTable) -> None:
    poses = np.random.default_rng(1).uniform(-np.pi / 4, np.pi / 4, size=(20, 4))
    fast = bellows.joint_inductances(bellows.JointPose(*poses.T))
    table = np.array([small_table.inductances(*pose) for pose in poses])
    np.testing.assert_allclose(table, fast, rtol=3e-5)


def test_table_names_follow_the_seed(small_table: bellows.JointInductanceTable) -> None:
    assert small_table.names == ("L_1a", "L_2a", "L_3b", "L_4b")


def test_table_returns_nan_outside_its_range(small_table: bellows.JointInductanceTable) -> None:
    values = small_table.inductances(0.0, 1.0, 0.0, 0.0)
    assert np.isnan(values[:2]).all() and np.isfinite(values[2:]).all()


def test_table_beyond_the_coil_clearance_is_infeasible() -> None:
    with pytest.raises(InfeasibleDesignError, match="reduce half_range_rad"):
        bellows.CircuitInductanceTable.build(CIRCUIT, half_range_rad=1.0)


@pytest.mark.parametrize(("change", "error", "match"), [
    ({"wire_radius_m": 0.005}, InfeasibleDesignError, "not below the pitch"),
    ({"turns": (1, 0, 1)}, ModelError, "whole number >= 1"),
    ({"pitch_m": -0.01}, ModelError, "pitch_m = -0.01"),
    ({"first_coil_arc_m": 0.05}, InfeasibleDesignError, "beyond the section length"),
])
def test_invalid_circuits_are_rejected(change: dict, error: type, match: str) -> None:
    fields = {**CIRCUIT.__dict__, **change}
    with pytest.raises(error, match=match):
        bellows.BellowsCircuit(**fields)


def test_bellows_index_outside_one_to_four_is_rejected() -> None:
    with pytest.raises(ModelError, match="not one of 1, 2, 3, 4"):
        bellows.bellows_azimuth_rad(5)
