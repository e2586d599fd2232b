"""Controller parameters -> configs -> controllers (the wiring shared by the node and the in-process loop)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.control.configuration import (
    CONTROLLER_DEFAULTS,
    ControlInput,
    ControllerMode,
    build_controller,
    control_step,
    controller_configs,
    controller_parameters,
    force_to_pressure_pa,
    forces_from_pressures_n,
)
from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.loop import ControllerStatus
from softinduct_ros.estimation.configuration import force_parameters
from softinduct_ros.models.mckibben import ForcePolynomial, polynomial_force_n

# An Eq 5.5 polynomial unlike Table 5.2's (the simulated muscle fitted in config/experiments/revolute.yaml).
FITTED = ForcePolynomial(-30.77, 5.693e-4, 23.78, -2.348e-3, 532.4, 0.29)
LENGTHS_M = np.array([0.23618, 0.24164])


@pytest.mark.parametrize("mode", list(ControllerMode))
def test_the_defaults_build_every_mode(mode: ControllerMode) -> None:
    controller = build_controller(mode, controller_parameters({"mode": mode.value}))
    assert hasattr(controller, "update")


def test_an_unknown_override_is_refused_by_name() -> None:
    with pytest.raises(ControlConfigError, match=r"\['revolute.kpp'\] are not controller core parameters"):
        controller_parameters({"revolute.kpp": 1.0})


@pytest.mark.parametrize(("feedback", "gains"), [("estimate", (18.15, 52.27, 4.16)), ("ground_truth", (19.80, 74.05, 3.4))])
def test_revolute_gains_are_table_5_3_of_the_feedback_type(feedback: str, gains: tuple[float, float, float]) -> None:
    config = controller_configs(controller_parameters({"feedback": feedback}))[ControllerMode.REVOLUTE_PID]
    assert (config.pid.kp, config.pid.ki, config.pid.kd) == pytest.approx(gains)


def test_the_joint_controller_scales_the_gains() -> None:
    values = controller_parameters({"revolute.joint_gain_scale": 0.5})
    config = controller_configs(values)[ControllerMode.REVOLUTE_JOINT]
    assert config.joint_pid.kp == pytest.approx(0.5 * 18.15) and config.joint_pid.ki == pytest.approx(0.5 * 52.27)


def test_a_non_positive_gain_scale_is_refused() -> None:
    with pytest.raises(ControlConfigError, match="revolute.joint_gain_scale = 0.0 must be finite and > 0"):
        controller_configs(controller_parameters({"revolute.joint_gain_scale": 0.0}))


def test_force_to_pressure_inverts_the_given_polynomial() -> None:
    pressure_pa = force_to_pressure_pa((FITTED, FITTED), 0.31e6)(0, 25.0, 0.25)
    assert 0.0 < pressure_pa < 0.31e6
    assert float(polynomial_force_n(FITTED, pressure_pa, 0.25)) == pytest.approx(25.0, abs=1e-6)


def test_forces_from_pressures_evaluate_eq_5_5_per_muscle() -> None:
    forces = forces_from_pressures_n((FITTED, FITTED), [0.1e6, 0.2e6], [0.25, 0.26])
    assert forces == pytest.approx([float(polynomial_force_n(FITTED, 0.1e6, 0.25)),
                                    float(polynomial_force_n(FITTED, 0.2e6, 0.26))])


def _preload_pressures(overrides: dict) -> np.ndarray:
    """P-only gains at zero error: both muscles are commanded the preload force (Eq 5.8)."""
    values = controller_parameters({"mode": "revolute_pid", "revolute.kp": 0.0, "revolute.ki": 0.0,
                                    "revolute.kd": 0.0} | overrides)
    controller = build_controller(ControllerMode.REVOLUTE_PID, values)
    command = control_step(ControllerMode.REVOLUTE_PID, controller, [0.0],
                           ControlInput(np.zeros(1), True, LENGTHS_M, np.full(2, 10.0)), 0.004)
    assert command.status is ControllerStatus.OK
    return np.asarray(command.pressure_pa)


def test_the_revolute_controller_inverts_the_parameters_polynomials() -> None:
    pressures = _preload_pressures(force_parameters((FITTED, FITTED)))
    forces = [float(polynomial_force_n(FITTED, p, length)) for p, length in zip(pressures, LENGTHS_M)]
    assert forces == pytest.approx([10.0, 10.0], abs=1e-6)
    assert not np.allclose(pressures, _preload_pressures({}))  # Table 5.2 by default: other pressures


def test_a_short_polynomial_list_is_refused_with_the_parameter() -> None:
    with pytest.raises(ControlConfigError, match="force_p00_n"):
        build_controller(ControllerMode.REVOLUTE_PID, controller_parameters({"force_p00_n": [1.0]}))


def test_missing_lengths_make_the_revolute_cycle_invalid() -> None:
    mode = ControllerMode.REVOLUTE_PID
    controller = build_controller(mode, controller_parameters({"mode": mode.value}))
    command = control_step(mode, controller, [0.1], ControlInput(np.zeros(1), True, None, np.full(2, 10.0)), 0.004)
    assert command.status is not ControllerStatus.OK


def test_defaults_keep_the_seed_limits() -> None:
    assert CONTROLLER_DEFAULTS["revolute.max_pressure_pa"] == pytest.approx(0.31e6)  # §5.2.3
    assert CONTROLLER_DEFAULTS["revolute.integral_limit_n"] == pytest.approx(50.0)  # §5.2.4
    assert math.degrees(CONTROLLER_DEFAULTS["continuum.angle_per_pressure_rad_per_pa"]) * 1e6 == pytest.approx(597.0)
