"""Tests of softinduct_ros.control.continuum."""

import math

import numpy as np
import pytest

from softinduct_ros.control.continuum import (
    ContinuumConfig,
    ContinuumFeedforwardController,
    ContinuumRateController,
    continuum_pressures_pa,
    feedforward_delta_pressure_pa,
)
from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.loop import ControllerStatus, InvalidInputPolicy

CONFIG = ContinuumConfig()
DT = 0.004  # 250 Hz


def test_seed_constants_in_si():
    assert CONFIG.rate_gain_per_s == 5.0
    assert math.degrees(CONFIG.angle_per_pressure_rad_per_pa) * 1e6 == pytest.approx(597.0)
    assert math.degrees(CONFIG.angle_offset_rad) == pytest.approx(3.45)
    assert (CONFIG.base_pressure_pa, CONFIG.max_pressure_pa) == (0.05e6, 0.20e6)


@pytest.mark.parametrize(("delta", "expected"), [(0.03e6, [0.08e6, 0.05e6]), (-0.02e6, [0.05e6, 0.07e6]),
                                                 (0.0, [0.05e6, 0.05e6]), (0.5e6, [0.2e6, 0.05e6])])  # fmt: skip
def test_eq_5_12_mapping(delta, expected):
    np.testing.assert_allclose(continuum_pressures_pa(CONFIG, delta), expected)


def test_constant_error_integrates_at_kc_over_acp():
    controller = ContinuumRateController()
    for _ in range(100):
        command = controller.update(0.01, 0.0, DT)
    expected = 100 * DT * 5.0 * 0.01 / CONFIG.angle_per_pressure_rad_per_pa
    assert command.delta_pressure_pa[0] == pytest.approx(expected)
    assert command.pressure_pa[0] > command.pressure_pa[1]  # positive error raises P1


def test_closed_loop_on_linear_plant_decays_at_kc():
    """Static plant α = a_cp ΔP + b_cp (Eq 5.13): the error shrinks by (1 - k_c dt) per step."""
    controller = ContinuumRateController()
    reference, n = math.radians(20.0), 250
    alpha = CONFIG.angle_offset_rad
    for _ in range(n):
        command = controller.update(reference, alpha, DT)
        alpha = (
            CONFIG.angle_per_pressure_rad_per_pa * command.delta_pressure_pa[0]
            + CONFIG.angle_offset_rad
        )
    expected = (reference - CONFIG.angle_offset_rad) * (1.0 - 5.0 * DT) ** n
    assert reference - alpha == pytest.approx(expected, rel=1e-9)


def test_delta_pressure_is_bounded_to_realisable_range():
    controller = ContinuumRateController()
    for _ in range(2000):
        command = controller.update(10.0, 0.0, DT)
    assert command.delta_pressure_pa[0] == pytest.approx(0.15e6)
    np.testing.assert_allclose(command.pressure_pa, [0.2e6, 0.05e6])
    recovered = controller.update(0.0, 1.0, DT)  # no wind-up: one step back moves off the bound
    assert recovered.delta_pressure_pa[0] < 0.15e6


def test_feedforward_inverts_eq_5_13():
    reference = math.radians(25.0)
    delta = feedforward_delta_pressure_pa(CONFIG, reference)
    assert CONFIG.angle_per_pressure_rad_per_pa * delta + CONFIG.angle_offset_rad == pytest.approx(
        reference
    )
    command = ContinuumFeedforwardController().update(reference)
    np.testing.assert_allclose(command.pressure_pa, continuum_pressures_pa(CONFIG, delta))


@pytest.mark.parametrize(
    ("policy", "expected"),
    [(InvalidInputPolicy.NEUTRAL, [0.05e6, 0.05e6]), (InvalidInputPolicy.VENT, [0.0, 0.0])],
)
def test_invalid_estimate_applies_policy(policy, expected):
    controller = ContinuumRateController(ContinuumConfig(invalid_input=policy))
    controller.update(0.2, 0.0, DT)
    before = controller.delta_pressure_pa
    command = controller.update(0.2, math.nan, DT)
    np.testing.assert_allclose(command.pressure_pa, expected)
    np.testing.assert_allclose(controller.delta_pressure_pa, before)


def test_invalid_flag_holds_and_zero_dt_repeats():
    controller = ContinuumRateController()
    first = controller.update(0.2, 0.0, DT)
    held = controller.update(0.2, 0.0, DT, valid=False)
    assert held.status is ControllerStatus.HOLD
    np.testing.assert_allclose(held.pressure_pa, first.pressure_pa)
    assert controller.update(0.2, 0.0, 0.0).status is ControllerStatus.ZERO_DT


def test_feedforward_nonfinite_reference_holds():
    controller = ContinuumFeedforwardController()
    first = controller.update(0.1)
    held = controller.update(math.nan)
    assert held.status is ControllerStatus.HOLD
    np.testing.assert_allclose(held.pressure_pa, first.pressure_pa)


def test_feedforward_holds_a_nonfinite_reference_at_most_its_limit_then_sends_the_base_pressures():
    controller = ContinuumFeedforwardController(ContinuumConfig(hold_limit_s=0.102))
    first = controller.update(0.1, DT)
    statuses = [controller.update(math.nan, DT).status for _ in range(40)]
    assert statuses.count(ControllerStatus.HOLD) == 25 and statuses.count(ControllerStatus.NEUTRAL) == 15
    np.testing.assert_allclose(controller.update(math.nan, DT).pressure_pa, [CONFIG.base_pressure_pa] * 2)
    assert controller.update(0.1, DT).status is ControllerStatus.OK
    held = controller.update(math.nan, DT)  # the count restarted
    assert held.status is ControllerStatus.HOLD
    np.testing.assert_allclose(held.pressure_pa, first.pressure_pa)


def test_reset_restarts_integrator_within_bounds():
    controller = ContinuumRateController()
    controller.reset(np.array([1.0e6]))
    assert controller.delta_pressure_pa[0] == pytest.approx(0.15e6)


def test_invalid_config_rejected():
    with pytest.raises(
        ControlConfigError, match="base_pressure_pa = 300000.0 must be < max_pressure_pa"
    ):
        ContinuumConfig(base_pressure_pa=0.3e6)


def test_a_hold_lasts_at_most_its_limit_then_the_base_pressures_go_out_until_valid_again():
    # an estimate that stays invalid (the tip beyond the calibrated range) must not freeze the
    # pressures for good: after hold_limit_s the neutral command (P_base on both) lets the spine
    # straighten back into range
    controller = ContinuumRateController(ContinuumConfig(hold_limit_s=0.102))
    first = controller.update(0.5, 0.0, DT)
    statuses = [controller.update(0.5, math.nan, DT) for _ in range(40)]  # 0.16 s invalid
    held = [c for c in statuses if c.status is ControllerStatus.HOLD]
    neutral = [c for c in statuses if c.status is ControllerStatus.NEUTRAL]
    assert len(held) == 25 and len(neutral) == 15  # 25 x 4 ms = 0.1 s <= 0.102 s held, then neutral
    np.testing.assert_allclose(held[-1].pressure_pa, first.pressure_pa)
    np.testing.assert_allclose(neutral[0].pressure_pa, [CONFIG.base_pressure_pa] * 2)
    assert controller.update(0.5, 0.0, DT).status is ControllerStatus.OK
    assert controller.update(0.5, math.nan, DT).status is ControllerStatus.HOLD  # the count restarted


def test_a_negative_hold_limit_is_refused():
    with pytest.raises(ControlConfigError, match="hold_limit_s"):
        ContinuumConfig(hold_limit_s=-1.0)
