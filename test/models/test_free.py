"""FREE kinematics against the seed's Ch II (Eqs 2.1-2.29, Table 2.1, §2.3.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models import free
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

# Table 2.1 (D0 = 10 cm, D_fiber = 1 mm): eta, m_alpha, m_beta, G_alpha, G_beta, beta_min, beta_max
TABLE_2_1 = [
    (1.0, 32, 32, 0.102, 0.102, -84.1, -5.88),
    (1.0, 64, 32, 0.204, 0.102, -78.0, -12.0),
    (1.0, 32, 64, 0.102, 0.204, -78.0, -12.0),
    (0.5, 32, 64, 0.204, 0.204, -78.0, 56.0),
    (0.25, 32, 64, 0.407, 0.204, -65.0, 50.0),
    (0.125, 32, 64, 0.815, 0.204, -30.0, 17.0),
]

BETAS = np.radians(np.linspace(-89.0, -1.0, 37))
ETAS = np.array([0.2, 0.5, 0.714, 1.0])[:, None]


@pytest.mark.parametrize(("eta", "m_alpha", "m_beta", "g_a", "g_b", "lo_deg", "hi_deg"), TABLE_2_1)
def test_feasible_range_reproduces_table_2_1(
    eta: float, m_alpha: int, m_beta: int, g_a: float, g_b: float, lo_deg: float, hi_deg: float
) -> None:
    feasible = free.feasible_beta_range(eta, m_alpha, m_beta, 1e-3, 0.10)
    assert feasible.g_alpha == pytest.approx(g_a, abs=6e-4)
    assert feasible.g_beta == pytest.approx(g_b, abs=6e-4)
    assert math.degrees(feasible.beta_min_rad) == pytest.approx(lo_deg, abs=0.5)
    assert math.degrees(feasible.beta_max_rad) == pytest.approx(hi_deg, abs=0.5)


def test_feasible_range_boundaries_touch_the_surface_area_curve() -> None:
    feasible = free.feasible_beta_range(0.25, 32, 64, 1e-3, 0.10)
    ends = free.normalized_surface_area(0.25, [feasible.beta_min_rad, feasible.beta_max_rad])
    np.testing.assert_allclose(ends, max(feasible.g_alpha, feasible.g_beta), rtol=1e-9)


@pytest.mark.parametrize(
    ("m_alpha", "m_beta", "family"),
    [
        (64, 32, free.LimitingFamily.ALPHA),
        (32, 64, free.LimitingFamily.BETA),
        (32, 32, free.LimitingFamily.BOTH),
    ],
)
def test_limiting_family_is_the_larger_g(
    m_alpha: int, m_beta: int, family: free.LimitingFamily
) -> None:
    assert free.feasible_beta_range(1.0, m_alpha, m_beta, 1e-3, 0.10).limiting_family is family


@pytest.mark.parametrize("eta", [0.05, 0.3, 0.7, 1.0])
def test_normalized_surface_area_peaks_at_minus_atan_eta(eta: float) -> None:
    betas = np.linspace(-math.pi / 2, -1e-9 if eta == 1.0 else math.pi / 2 - 1e-9, 20001)
    area = free.normalized_surface_area(eta, betas)
    peak = int(np.argmax(area))
    assert betas[peak] == pytest.approx(-math.atan(eta), abs=2e-4)
    assert area[peak] == pytest.approx(1 / (1 + eta), rel=1e-7)
    assert np.all(np.diff(area[: peak + 1]) > 0) and np.all(np.diff(area[peak:]) < 0)


def test_feasible_range_rejects_too_many_fibers() -> None:
    with pytest.raises(InfeasibleDesignError, match=r"not below 1/\(1 \+ eta\) = 0.5"):
        free.feasible_beta_range(1.0, 200, 32, 1e-3, 0.10)


def test_beta_lm_of_mckibben_is_54_7_deg() -> None:
    assert math.degrees(float(free.locked_beta_rad(1.0))) == pytest.approx(-54.7356, abs=1e-4)
    assert free.BETA_LM_MIN_RAD == pytest.approx(-math.acos(1.0 / math.sqrt(3.0)), abs=1e-12)


def test_locked_eta_inverts_locked_beta() -> None:
    etas = np.linspace(0.01, 1.0, 50)
    np.testing.assert_allclose(free.locked_eta(free.locked_beta_rad(etas)), etas, rtol=1e-10)


def test_volume_derivative_vanishes_at_beta_lm() -> None:
    etas = np.array([0.1, 0.5, 0.714, 1.0])
    dv = free.volume_derivative_m3_per_rad(etas, free.locked_beta_rad(etas), 0.05, 0.034)
    np.testing.assert_allclose(dv, 0.0, atol=1e-15)


def test_volume_derivative_matches_finite_difference() -> None:
    h = 1e-6
    numeric = (
        free.volume_m3(ETAS, BETAS + h, 0.05, 0.03) - free.volume_m3(ETAS, BETAS - h, 0.05, 0.03)
    ) / (2 * h)
    analytic = free.volume_derivative_m3_per_rad(ETAS, BETAS, 0.05, 0.03)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-12)


def test_volume_is_cylinder_of_length_and_diameter() -> None:
    g = free.free_geometry(ETAS, BETAS, 0.05, 0.03)
    np.testing.assert_allclose(g.volume_m3, math.pi / 4 * g.diameter_m**2 * g.length_m, rtol=1e-12)
    np.testing.assert_allclose(g.surface_area_m2, math.pi * g.diameter_m * g.length_m, rtol=1e-12)


def test_volume_matches_closed_form_eq_2_15() -> None:
    eta, beta, b, d0 = 0.6, np.radians(-30.0), 0.05, 0.03
    gamma = math.sqrt(1 - eta**2 * math.cos(beta) ** 2)
    expected = (
        math.pi
        / 4
        * d0**2
        * b
        * math.cos(beta)
        * (gamma - eta * math.sin(beta)) ** 2
        / (1 + eta) ** 2
    )
    assert float(free.volume_m3(eta, beta, b, d0)) == pytest.approx(expected, rel=1e-12)


def test_fiber_lengths_and_diameters_agree_for_both_families() -> None:
    """Eqs 2.1-2.2 with n from Eq 2.9: both families span the same l and D."""
    eta, b_beta, d0 = 0.6, 0.05, 0.03
    g = free.free_geometry(eta, BETAS, b_beta, d0)
    b_alpha = b_beta / eta
    np.testing.assert_allclose(b_alpha * np.cos(g.alpha_rad), g.length_m, rtol=1e-12)
    n_alpha = b_alpha / (math.pi * d0) + g.rotation_turns
    n_beta = -b_beta / (math.pi * d0) + g.rotation_turns
    np.testing.assert_allclose(b_alpha * np.sin(g.alpha_rad) / (n_alpha * math.pi), g.diameter_m)
    np.testing.assert_allclose(b_beta * np.sin(BETAS) / (n_beta * math.pi), g.diameter_m)


def test_mckibben_does_not_rotate_and_has_d0_at_minus_90() -> None:
    turns = free.rotation_turns(1.0, BETAS, 0.34, 0.032)
    np.testing.assert_allclose(turns, 0.0, atol=1e-12)
    assert float(free.diameter_m(0.5, -math.pi / 2, 0.032)) == pytest.approx(0.032, rel=1e-12)


def test_alpha_follows_eq_2_6() -> None:
    assert float(free.alpha_rad(0.5, 0.0)) == pytest.approx(math.acos(0.5), rel=1e-12)


def test_eta_above_one_is_rejected() -> None:
    with pytest.raises(ModelError, match=r"eta = 1.2 is outside 0 < eta <= 1"):
        free.alpha_rad(1.2, -0.3)


def test_positive_beta_for_mckibben_is_rejected() -> None:
    with pytest.raises(ModelError, match=r"beta = 10 deg is not below alpha"):
        free.diameter_m(1.0, math.radians(10.0), 0.03)


def test_beta_below_minus_90_is_rejected() -> None:
    with pytest.raises(ModelError, match=r"below -90 deg"):
        free.volume_m3(0.5, -2.0, 0.05, 0.03)


def test_design_case_study_of_section_2_3_1() -> None:
    design = free.design_from_spec(0.05, 0.04, 0.25, 0.025, math.radians(10.0))
    assert design.eta == pytest.approx(0.714, abs=5e-4)
    assert design.b_beta_m == pytest.approx(0.0505, abs=5e-5)
    assert design.d0_m == pytest.approx(0.034, abs=5e-5)
    assert math.degrees(design.beta1_rad) == pytest.approx(-8.2, abs=0.05)


def test_design_meets_its_spec() -> None:
    design = free.design_from_spec(0.05, 0.04, 0.25, 0.025, math.radians(10.0))
    g = free.free_geometry(
        design.eta, [design.beta1_rad, design.beta2_rad], design.b_beta_m, design.d0_m
    )
    np.testing.assert_allclose(g.length_m, [0.05, 0.04], rtol=1e-12)
    assert g.diameter_m[1] == pytest.approx(0.025, rel=1e-12)
    assert g.rotation_turns[0] - g.rotation_turns[1] == pytest.approx(0.25, abs=1e-10)
    assert design.beta2_rad - design.beta_lm_rad == pytest.approx(math.radians(10.0), abs=1e-12)
    assert float(free.locked_beta_rad(design.eta)) == pytest.approx(design.beta_lm_rad, abs=1e-10)


def test_design_rejects_unreachable_rotation() -> None:
    with pytest.raises(InfeasibleDesignError, match=r"2.5 turns is out of reach.*0 to 0.382"):
        free.design_from_spec(0.05, 0.04, 2.5, 0.025, math.radians(10.0))


def test_design_rejects_stroke_beyond_locked_manifold() -> None:
    with pytest.raises(InfeasibleDesignError, match=r"60.0%\) exceeds the 29.0%"):
        free.design_from_spec(0.05, 0.02, 0.25, 0.025, math.radians(10.0))


def test_design_rejects_extension() -> None:
    with pytest.raises(ModelError, match=r"l2 = 0.06 m must be shorter than l1 = 0.05 m"):
        free.design_from_spec(0.05, 0.06, 0.25, 0.025, math.radians(10.0))


def test_mckibben_braid_state_follows_eqs_2_1_and_2_2() -> None:
    lengths = np.array([0.20, 0.25, 0.29])
    state = free.mckibben_braid_state(0.34, 3.375, lengths)
    np.testing.assert_allclose(0.34 * np.cos(state.braid_angle_rad), lengths, rtol=1e-12)
    expected_d = 0.34 * np.sin(state.braid_angle_rad) / (3.375 * math.pi)
    np.testing.assert_allclose(state.diameter_m, expected_d, rtol=1e-12)


def test_mckibben_braid_state_is_the_eta_1_free() -> None:
    state = free.mckibben_braid_state(0.34, 3.375, 0.25)
    d0 = float(free.mckibben_d0_m(0.34, 3.375))
    expected = free.diameter_m(1.0, -state.braid_angle_rad, d0)
    assert float(state.diameter_m) == pytest.approx(float(expected), rel=1e-12)
    assert d0 == pytest.approx(0.032, abs=1e-4)  # §3.5: D0 = 3.2 cm


def test_mckibben_braid_longer_than_fiber_is_rejected() -> None:
    with pytest.raises(ModelError, match=r"length 0.35 m exceeds the fiber length 0.34 m"):
        free.mckibben_braid_state(0.34, 3.375, [0.3, 0.35])
