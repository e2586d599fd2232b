"""Tests of softinduct_ros.control.bellows."""

import numpy as np
import pytest

from softinduct_ros.control.bellows import (
    BELLOWS_0KG,
    BELLOWS_9KG,
    BellowsConfig,
    BellowsRateController,
    bellows_pressures_pa,
)
from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.loop import ControllerStatus, InvalidInputPolicy

DT = 0.015  # the seed's loop period


def test_seed_constants_in_si():
    assert BELLOWS_0KG.pressure_per_angle_pa_per_rad == pytest.approx(0.084e6)
    assert (BELLOWS_0KG.kp_per_s, BELLOWS_0KG.kd, BELLOWS_9KG.kd) == (2.0, 0.0, 0.1)
    assert (BELLOWS_0KG.base_pressure_pa, BELLOWS_0KG.max_pressure_pa) == (0.2e6, 0.41e6)
    assert BELLOWS_0KG.derivative_window == 10


def test_eq_6_14_mapping():
    np.testing.assert_allclose(
        bellows_pressures_pa(BELLOWS_0KG, (0.01e6, 0.03e6)), [0.17e6, 0.21e6, 0.23e6, 0.19e6]
    )


@pytest.mark.parametrize(("component", "up", "down"), [(0, 1, 3), (1, 2, 0)])
def test_positive_error_raises_the_driving_bellows(component, up, down):
    reference = np.zeros(2)
    reference[component] = 0.1
    command = BellowsRateController().update(reference, (0.0, 0.0), DT)
    assert command.pressure_pa[up] > 0.2e6 > command.pressure_pa[down]
    others = [i for i in range(4) if i not in (up, down)]
    np.testing.assert_allclose(command.pressure_pa[others], 0.2e6)


def test_constant_error_integrates_at_ap_kp():
    controller = BellowsRateController()
    for _ in range(20):
        command = controller.update((0.1, -0.05), (0.0, 0.0), DT)
    np.testing.assert_allclose(
        command.delta_pressure_pa, 0.084e6 * 2.0 * np.array([0.1, -0.05]) * 20 * DT
    )


def test_kd_uses_regression_slope_of_the_error():
    """A ramping estimate gives ė = -slope; k_d adds a_p k_d ė per second to dΔP/dt."""
    slope = 0.5
    rates = {}
    for config in (BELLOWS_0KG, BELLOWS_9KG):
        controller = BellowsRateController(config)
        for k in range(12):
            previous = controller.delta_pressure_pa
            controller.update((0.0, 0.0), (slope * k * DT, 0.0), DT)
        rates[config.kd] = (controller.delta_pressure_pa - previous)[0] / DT
    difference = rates[0.1] - rates[0.0]
    assert difference == pytest.approx(0.084e6 * 0.1 * -slope)


def test_pressures_stay_within_limits_under_large_error():
    controller = BellowsRateController()
    for _ in range(1000):
        command = controller.update((5.0, -5.0), (0.0, 0.0), DT)
    assert np.all(command.pressure_pa >= 0.0) and np.all(command.pressure_pa <= 0.41e6)
    np.testing.assert_allclose(np.abs(command.delta_pressure_pa), 0.2e6)


def test_invalid_estimate_neutral_is_base_pressure():
    controller = BellowsRateController(BellowsConfig(invalid_input=InvalidInputPolicy.NEUTRAL))
    controller.update((0.1, 0.1), (0.0, 0.0), DT)
    command = controller.update((0.1, 0.1), (0.0, 0.0), DT, valid=(True, False))
    assert command.status is ControllerStatus.NEUTRAL
    np.testing.assert_allclose(command.pressure_pa, 0.2e6)


def test_wrong_shape_raises():
    with pytest.raises(ControlError, match=r"must have shape \(2,\)"):
        BellowsRateController().update((0.1,), (0.0, 0.0), DT)


def test_invalid_config_rejected():
    with pytest.raises(ControlConfigError, match="derivative_window = 1 must be an integer >= 2"):
        BellowsConfig(derivative_window=1)
