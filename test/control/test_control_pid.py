"""Tests of softinduct_ros.control.pid."""

import math

import pytest

from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.pid import (
    AntiWindup,
    DerivativeSource,
    Pid,
    PidConfig,
    PidState,
    PidStatus,
    cutoff_to_time_constant_s,
    pid_step,
)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"kp": -1.0}, "kp = -1.0 must be >= 0"),
        ({"ki": math.nan}, "ki = nan must be a finite number"),
        ({"kd": math.inf}, "kd = inf must be a finite number"),
        ({"output_min": 1.0, "output_max": 0.0}, "output_min = 1.0 must be < output_max"),
        ({"integral_min": 5.0, "integral_max": 5.0}, "integral_min = 5.0 must be < integral_max"),
        ({"tracking_time_constant_s": 0.0}, "tracking_time_constant_s = 0.0 must be > 0"),
        ({"derivative_filter_time_constant_s": -0.1}, "derivative_filter_time_constant_s"),
        ({"antiwindup": "clamp"}, "is not an AntiWindup"),
    ],
)
def test_invalid_config_is_rejected_with_reason(changes, match):
    with pytest.raises(ControlConfigError, match=match):
        PidConfig(**changes)


def test_back_calculation_without_default_tracking_constant_is_rejected():
    with pytest.raises(ControlConfigError, match="set tracking_time_constant_s"):
        PidConfig(ki=1.0, antiwindup=AntiWindup.BACK_CALCULATION)


def test_default_tracking_constant_follows_control_toolbox():
    assert PidConfig(kp=2.0, ki=4.0).tracking_time_constant == pytest.approx(0.5)
    assert PidConfig(kp=2.0, ki=4.0, kd=1.0).tracking_time_constant == pytest.approx(0.5)
    assert PidConfig(kp=1.0, ki=1.0, kd=4.0).tracking_time_constant == pytest.approx(2.0)


def test_terms_match_hand_computation():
    config = PidConfig(kp=2.0, ki=3.0, kd=0.5)
    state, _, _ = pid_step(PidState(), config, 1.0, None, 0.1)
    state, output, status = pid_step(state, config, 2.0, None, 0.1)
    assert state.p_term == pytest.approx(4.0)
    assert state.i_term == pytest.approx(3.0 * (1.0 * 0.1 + 2.0 * 0.1))
    assert state.d_term == pytest.approx(0.5 * (2.0 - 1.0) / 0.1)
    assert output == pytest.approx(4.0 + 0.9 + 5.0)
    assert status is PidStatus.OK


def test_feedforward_is_added_before_saturation():
    config = PidConfig(kp=1.0, output_max=10.0)
    _, output, status = pid_step(PidState(), config, 3.0, None, 0.1, feedforward=8.0)
    assert output == 10.0
    assert status is PidStatus.SATURATED


def test_integral_term_is_clamped():
    config = PidConfig(ki=100.0, integral_min=-50.0, integral_max=50.0)
    state = PidState()
    for _ in range(100):
        state, _, _ = pid_step(state, config, 1.0, None, 0.01)
    assert state.i_term == pytest.approx(50.0)


def test_zero_dt_returns_last_output_without_state_change():
    config = PidConfig(kp=1.0, ki=1.0)
    state, first, _ = pid_step(PidState(), config, 1.0, None, 0.1)
    new_state, output, status = pid_step(state, config, 7.0, None, 0.0)
    assert (new_state, output, status) == (state, first, PidStatus.ZERO_DT)


def test_negative_dt_raises():
    with pytest.raises(ControlError, match="dt = -0.1 s is negative"):
        pid_step(PidState(), PidConfig(kp=1.0), 1.0, None, -0.1)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("where", ["error", "measurement", "dt", "feedforward", "error_rate"])
def test_nonfinite_input_holds_last_output(where, bad):
    config = PidConfig(kp=1.0, ki=1.0, kd=0.1)
    state, last, _ = pid_step(PidState(), config, 1.0, 0.0, 0.1)
    args = {"error": 2.0, "measurement": 0.5, "dt": 0.1, "feedforward": 0.0, "error_rate": 0.0}
    args[where] = bad
    new_state, output, status = pid_step(state, config, **args)
    assert (new_state, output, status) == (state, last, PidStatus.NONFINITE_INPUT)


def _setpoint_step_d_term(source):
    config = PidConfig(kd=1.0, derivative_source=source)
    state, _, _ = pid_step(PidState(), config, 0.0, 0.0, 0.01)
    state, _, _ = pid_step(state, config, 1.0, 0.0, 0.01)  # set-point jumps 0 -> 1
    return state.d_term


def test_derivative_on_measurement_has_no_setpoint_kick():
    assert _setpoint_step_d_term(DerivativeSource.ERROR) == pytest.approx(100.0)
    assert _setpoint_step_d_term(DerivativeSource.MEASUREMENT) == 0.0


def test_derivative_on_measurement_opposes_measurement_rise():
    config = PidConfig(kd=2.0, derivative_source=DerivativeSource.MEASUREMENT)
    state, _, _ = pid_step(PidState(), config, 0.0, 1.0, 0.5)
    state, _, _ = pid_step(state, config, -1.0, 2.0, 0.5)
    assert state.d_term == pytest.approx(-2.0 * (2.0 - 1.0) / 0.5)


def test_derivative_on_measurement_requires_measurement():
    config = PidConfig(kd=1.0, derivative_source=DerivativeSource.MEASUREMENT)
    with pytest.raises(ControlError, match="measurement is None"):
        pid_step(PidState(), config, 1.0, None, 0.1)


def test_derivative_filter_is_first_order_backward_euler():
    tau, dt = 0.05, 0.01
    config = PidConfig(kd=1.0, derivative_filter_time_constant_s=tau)
    state, _, _ = pid_step(PidState(), config, 0.0, None, dt)
    state, _, _ = pid_step(state, config, 0.01, None, dt)  # raw rate 1
    assert state.rate == pytest.approx(dt / (tau + dt))
    state, _, _ = pid_step(state, config, 0.02, None, dt)
    gain = dt / (tau + dt)
    assert state.rate == pytest.approx(gain + gain * (1.0 - gain))


def test_cutoff_conversion():
    assert cutoff_to_time_constant_s(10.0) == pytest.approx(1.0 / (2.0 * math.pi * 10.0))


def test_error_rate_replaces_finite_difference():
    config = PidConfig(kd=2.0)
    state, _, _ = pid_step(PidState(), config, 5.0, None, 0.1, error_rate=3.0)
    assert state.d_term == pytest.approx(6.0)


def _overshoot_on_saturating_integrator(antiwindup):
    """Plant y' = u with |u| <= 0.2, set-point 1: the output saturates for ~5 s."""
    config = PidConfig(
        kp=2.0, ki=1.0, output_min=-0.2, output_max=0.2, antiwindup=antiwindup,
        tracking_time_constant_s=0.5,
    )  # fmt: skip
    state, y, peak = PidState(), 0.0, 0.0
    for _ in range(3000):
        state, u, _ = pid_step(state, config, 1.0 - y, y, 0.01)
        y += u * 0.01
        peak = max(peak, y)
    return peak - 1.0, y


@pytest.mark.parametrize(
    "antiwindup",
    [AntiWindup.CLAMP, AntiWindup.BACK_CALCULATION, AntiWindup.CONDITIONAL_INTEGRATION],
)
def test_antiwindup_strategy_cuts_overshoot(antiwindup):
    baseline, _ = _overshoot_on_saturating_integrator(AntiWindup.NONE)
    overshoot, final = _overshoot_on_saturating_integrator(antiwindup)
    assert baseline > 0.3
    assert overshoot < 0.1 * baseline
    assert final == pytest.approx(1.0, abs=1e-3)


def test_clamp_keeps_integrating_out_of_saturation_but_conditional_does_not():
    config = {"ki": 1.0, "output_min": -1.0, "output_max": 1.0}
    # p-term alone saturates high (kp e = 5) while the error is positive: both freeze
    for strategy in (AntiWindup.CLAMP, AntiWindup.CONDITIONAL_INTEGRATION):
        state, _, _ = pid_step(
            PidState(), PidConfig(kp=5.0, **config, antiwindup=strategy), 1.0, None, 0.1
        )
        assert state.i_term == 0.0
    # saturated high by the feed-forward, negative error pulls back: CLAMP integrates
    clamp = PidConfig(**config, antiwindup=AntiWindup.CLAMP)
    conditional = PidConfig(**config, antiwindup=AntiWindup.CONDITIONAL_INTEGRATION)
    clamp_state, _, _ = pid_step(PidState(), clamp, -1.0, None, 0.1, feedforward=5.0)
    conditional_state, _, _ = pid_step(PidState(), conditional, -1.0, None, 0.1, feedforward=5.0)
    assert clamp_state.i_term == pytest.approx(-0.1)
    assert conditional_state.i_term == 0.0


def test_set_gains_rejects_invalid_and_keeps_old():
    pid = Pid(PidConfig(kp=1.0))
    with pytest.raises(ControlConfigError, match="kp = -2.0 must be >= 0"):
        pid.set_gains(pid.config.replace(kp=-2.0))
    with pytest.raises(ControlConfigError, match="expected a PidConfig"):
        pid.set_gains({"kp": 3.0})  # type: ignore[arg-type]
    assert pid.config.kp == 1.0
    assert pid.update(2.0, 0.1) == pytest.approx(2.0)


def test_set_gains_is_bumpless_and_clamps_integral():
    pid = Pid(PidConfig(ki=10.0))
    for _ in range(10):
        pid.update(1.0, 0.1)
    assert pid.state.i_term == pytest.approx(10.0)
    pid.set_gains(PidConfig(ki=1.0, integral_min=-4.0, integral_max=4.0))
    assert pid.state.i_term == 4.0
    assert pid.update(0.0, 0.1) == pytest.approx(4.0)


def test_reset_clears_state_or_keeps_integral():
    pid = Pid(PidConfig(kp=1.0, ki=1.0))
    pid.update(1.0, 1.0)
    pid.reset(keep_integral=True)
    assert pid.state == PidState(i_term=1.0)
    pid.reset()
    assert pid.state == PidState()


def test_pid_class_reports_status():
    pid = Pid(PidConfig(kp=1.0, output_max=0.5))
    pid.update(1.0, 0.1)
    assert pid.status is PidStatus.SATURATED
    assert pid.state.saturated
    pid.update(math.nan, 0.1)
    assert pid.status is PidStatus.NONFINITE_INPUT
