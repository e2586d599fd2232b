"""Tests of softinduct_ros.control.revolute (sign conventions, compensation, preload, fallbacks)."""

import math

import numpy as np
import pytest

from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.loop import ControllerStatus, InvalidInputPolicy
from softinduct_ros.control.pid import DerivativeSource, PidState
from softinduct_ros.control.revolute import (
    ENCODER_PID,
    SMART_BRAID_PID,
    FeedbackSource,
    RevoluteGeometry,
    RevoluteJointConfig,
    RevoluteJointController,
    RevolutePidConfig,
    RevolutePidController,
    compensated_errors_rad,
    table_5_3_pid,
)

NEUTRAL = (0.25, 0.25)
GEOMETRY = RevoluteGeometry(neutral_length_m=NEUTRAL)
STIFF = RevoluteGeometry(neutral_length_m=NEUTRAL, connection_compliance_m_per_n=(0.0, 0.0))
PA_PER_N = 1.0e4
DT = 0.004  # 250 Hz


def linear_force_to_pressure(index: int, force_n: float, length_m: float) -> float:
    return PA_PER_N * force_n


def lengths_for(geometry, angles_rad, forces_n):
    """Actuator lengths that give per-actuator angles under Eq 5.3 (independent forward model)."""
    r = geometry.pulley_radius_m
    c1, c2 = geometry.connection_compliance_m_per_n
    x1 = r * angles_rad[0] + forces_n[0] * c1
    x2 = r * angles_rad[1] - forces_n[1] * c2
    return np.array([NEUTRAL[0] - x1, NEUTRAL[1] + x2])


CONTROLLERS = {
    "pid": lambda geometry=STIFF, **kw: RevolutePidController(
        RevolutePidConfig(geometry=geometry, **kw), linear_force_to_pressure
    ),
    "joint": lambda geometry=STIFF, **kw: RevoluteJointController(
        RevoluteJointConfig(geometry=geometry, **kw), linear_force_to_pressure
    ),
}


def test_table_5_3_defaults():
    assert (SMART_BRAID_PID.kp, SMART_BRAID_PID.kd, SMART_BRAID_PID.ki) == (18.15, 4.16, 52.27)
    assert (ENCODER_PID.kp, ENCODER_PID.kd, ENCODER_PID.ki) == (19.80, 3.4, 74.05)
    assert SMART_BRAID_PID.integral_max == 50.0 and SMART_BRAID_PID.integral_min == -50.0
    assert table_5_3_pid(FeedbackSource.ENCODER) is ENCODER_PID
    assert GEOMETRY.pulley_radius_m == 0.0254
    assert GEOMETRY.connection_compliance_m_per_n == pytest.approx((0.0547e-3, 0.110e-3))


def test_compliance_compensation_removes_cable_stretch():
    forces = np.array([30.0, 12.0])
    lengths = lengths_for(GEOMETRY, (0.2, 0.2), forces)
    np.testing.assert_allclose(
        compensated_errors_rad(GEOMETRY, 0.2, lengths, forces), [0.0, 0.0], atol=1e-12
    )
    uncompensated = compensated_errors_rad(STIFF, 0.2, lengths, forces)
    assert abs(uncompensated[1]) > 0.04  # 12 N * 0.11 mm/N / 25.4 mm ≈ 3°


@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
@pytest.mark.parametrize("feedback", list(FeedbackSource))
def test_positive_error_raises_actuator_1_pressure(kind, feedback):
    forces = np.array([10.0, 10.0])
    lengths = lengths_for(STIFF, (0.0, 0.0), forces)
    at_target = CONTROLLERS[kind](feedback=feedback).update(0.0, lengths, forces, DT, angle_rad=0.0)
    below = CONTROLLERS[kind](feedback=feedback).update(0.2, lengths, forces, DT, angle_rad=0.0)
    assert below.pressure_pa[0] > at_target.pressure_pa[0]
    assert below.pressure_pa[1] <= at_target.pressure_pa[1]
    assert below.status is ControllerStatus.OK


def test_pid_controller_lowers_actuator_2_pressure_for_positive_error():
    forces = np.array([10.0, 10.0])
    command = CONTROLLERS["pid"]().update(0.2, lengths_for(STIFF, (0.0, 0.0), forces), forces, DT)
    assert command.pressure_pa[1] < PA_PER_N * 10.0


def _static_windup(kind, force_gain=1.0, steps=2000):
    """Joint held still while the two sensors disagree by ±0.2 rad; forces follow commands."""
    controller = CONTROLLERS[kind](preload_n=10.0)
    lengths = lengths_for(STIFF, (-0.2, 0.2), (0.0, 0.0))
    forces = np.array([10.0, 10.0])
    for _ in range(steps):
        command = controller.update(0.0, lengths, forces, DT)
        forces = force_gain * command.force_n
    return float(np.min(forces)), controller


def test_independent_pids_wind_the_preload_up():
    preload, controller = _static_windup("pid")
    assert preload > 55.0  # F_pre + k_p δ + 50 N integral limit (seed: ~70 N)
    assert controller.pid_states[0].i_term == pytest.approx(50.0)


def test_joint_controller_keeps_the_preload():
    preload, _ = _static_windup("joint")
    assert preload == pytest.approx(10.0, abs=0.1)


def test_joint_controller_preload_loop_corrects_force_model_error():
    preload, controller = _static_windup("joint", force_gain=0.8, steps=3000)
    assert preload == pytest.approx(10.0, abs=0.2)
    assert controller.pid_states[1].i_term == pytest.approx(2.5, abs=0.1)  # 10 / 0.8 - 10


@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
def test_pressures_are_clipped_to_limits(kind):
    forces = np.array([10.0, 10.0])
    lengths = lengths_for(STIFF, (0.0, 0.0), forces)
    high = CONTROLLERS[kind](max_pressure_pa=0.2e6).update(10.0, lengths, forces, DT)
    low = CONTROLLERS[kind](max_pressure_pa=0.2e6).update(-10.0, lengths, forces, DT)
    assert high.pressure_pa[0] == 0.2e6
    assert low.pressure_pa[1] == 0.2e6
    assert np.all(high.force_n >= 0.0) and np.all(low.force_n >= 0.0)


def test_pid_controller_forces_never_negative():
    forces = np.array([10.0, 10.0])
    command = CONTROLLERS["pid"]().update(-5.0, lengths_for(STIFF, (0.0, 0.0), forces), forces, DT)
    assert command.force_n[0] == 0.0
    assert command.pressure_pa[0] == 0.0


@pytest.mark.parametrize(
    ("policy", "expected_pa", "status"),
    [
        (InvalidInputPolicy.HOLD, None, ControllerStatus.HOLD),
        (InvalidInputPolicy.NEUTRAL, [1.0e5, 1.0e5], ControllerStatus.NEUTRAL),
        (InvalidInputPolicy.VENT, [0.0, 0.0], ControllerStatus.VENT),
    ],
)
@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
def test_invalid_input_applies_policy_and_freezes_loops(kind, policy, expected_pa, status):
    controller = CONTROLLERS[kind](invalid_input=policy)
    forces = np.array([10.0, 10.0])
    lengths = lengths_for(STIFF, (0.0, 0.0), forces)
    first = controller.update(0.1, lengths, forces, DT)
    states = controller.pid_states
    command = controller.update(0.1, lengths, forces, DT, valid=(True, False))
    expected = first.pressure_pa if expected_pa is None else expected_pa
    np.testing.assert_allclose(command.pressure_pa, expected)
    assert command.status is status
    assert controller.pid_states == states
    assert math.isnan(command.preload_n)


@pytest.mark.parametrize("bad", ["nan_length", "nan_reference", "nan_dt", "no_encoder_angle"])
def test_nonfinite_or_missing_inputs_hold(bad):
    controller = CONTROLLERS["joint"](feedback=FeedbackSource.ENCODER)
    forces = np.array([10.0, 10.0])
    lengths = lengths_for(STIFF, (0.0, 0.0), forces)
    first = controller.update(0.1, lengths, forces, DT, angle_rad=0.0)
    args = {
        "reference_rad": 0.1,
        "lengths_m": lengths,
        "forces_n": forces,
        "dt_s": DT,
        "angle_rad": 0.0,
    }
    args.update({
        "nan_length": {"lengths_m": [math.nan, 0.25]},
        "nan_reference": {"reference_rad": math.nan},
        "nan_dt": {"dt_s": math.inf},
        "no_encoder_angle": {"angle_rad": None},
    }[bad])  # fmt: skip
    command = controller.update(**args)
    assert command.status is ControllerStatus.HOLD
    np.testing.assert_allclose(command.pressure_pa, first.pressure_pa)


def test_force_to_pressure_failure_falls_back_without_advancing():
    def failing(index, force_n, length_m):
        raise ValueError("outside the Eq 5.5 domain")

    controller = RevolutePidController(RevolutePidConfig(geometry=STIFF), failing)
    command = controller.update(0.1, NEUTRAL, (10.0, 10.0), DT)
    assert command.status is ControllerStatus.HOLD
    assert controller.pid_states == (PidState(), PidState())


def test_dt_rules():
    controller = CONTROLLERS["pid"]()
    first = controller.update(0.1, NEUTRAL, (10.0, 10.0), DT)
    repeat = controller.update(0.3, NEUTRAL, (10.0, 10.0), 0.0)
    assert repeat.status is ControllerStatus.ZERO_DT
    np.testing.assert_allclose(repeat.pressure_pa, first.pressure_pa)
    with pytest.raises(ControlError, match="negative"):
        controller.update(0.1, NEUTRAL, (10.0, 10.0), -DT)
    with pytest.raises(ControlError, match=r"must have shape \(2,\)"):
        controller.update(0.1, (0.25,), (10.0, 10.0), DT)


def test_integral_term_limit_is_50_newton():
    controller = CONTROLLERS["pid"]()
    for _ in range(3000):
        controller.update(0.3, NEUTRAL, (10.0, 10.0), DT)
    assert max(abs(s.i_term) for s in controller.pid_states) == pytest.approx(50.0)


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (
            lambda: RevoluteGeometry(neutral_length_m=(0.0, 0.25)),
            r"neutral_length_m\[0\] = 0.0 must be > 0",
        ),
        (lambda: RevoluteGeometry(neutral_length_m=(0.25,)), "needs 2 values"),
        (
            lambda: RevolutePidConfig(geometry=STIFF, derivative_window=1),
            "derivative_window = 1 must be an integer >= 2",
        ),
        (
            lambda: RevolutePidConfig(geometry=STIFF, preload_n=-1.0),
            "preload_n = -1.0 must be >= 0",
        ),
        (
            lambda: RevolutePidConfig(
                geometry=STIFF,
                pid=SMART_BRAID_PID.replace(derivative_source=DerivativeSource.MEASUREMENT),
            ),
            "derivative_source must be ERROR",
        ),
        (
            lambda: RevoluteJointConfig(
                geometry=STIFF, preload_pid=SMART_BRAID_PID.replace(output_max=0.0)
            ),
            "preload_pid.output_max = 0.0 must be > 0",
        ),
    ],
)
def test_invalid_configs_are_rejected(build, match):
    with pytest.raises(ControlConfigError, match=match):
        build()


def test_non_callable_force_to_pressure_is_rejected():
    with pytest.raises(ControlConfigError, match="must be callable"):
        RevolutePidController(RevolutePidConfig(geometry=STIFF), 3.0)  # type: ignore[arg-type]


@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
def test_a_hold_beyond_its_limit_sends_the_preload_at_the_neutral_lengths(kind):
    controller = CONTROLLERS[kind](hold_limit_s=0.01)
    forces = np.array([10.0, 10.0])
    lengths = lengths_for(STIFF, (0.0, 0.0), forces)
    first = controller.update(0.1, lengths, forces, DT)
    held = controller.update(0.1, lengths, forces, DT, valid=False)  # 4 ms invalid
    assert held.status is ControllerStatus.HOLD
    np.testing.assert_allclose(held.pressure_pa, first.pressure_pa)
    for _ in range(2):
        command = controller.update(0.1, lengths, forces, DT, valid=False)  # 8, 12 ms
    assert command.status is ControllerStatus.NEUTRAL
    np.testing.assert_allclose(command.pressure_pa, [1.0e5, 1.0e5])  # F_pre 10 N x PA_PER_N
