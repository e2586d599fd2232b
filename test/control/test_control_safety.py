"""Tests of softinduct_ros.control.safety (properties with hypothesis, then each transition)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.safety import (
    OverLimitPolicy,
    PressureSafety,
    SafeState,
    SafetyConfig,
    SafetyEvent,
    SafetyMode,
    activate,
    check_setpoint,
    initial_state,
    reset_estop,
    set_estop,
    step,
)

LIMITS = (0.31e6, 0.20e6)
CONFIG = SafetyConfig(max_pressure_pa=LIMITS, rise_rate_pa_per_s=1.0e6, fall_rate_pa_per_s=2.0e6)

any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
setpoints = st.one_of(
    st.none(),
    st.lists(any_float, min_size=0, max_size=4),
    st.lists(st.floats(0.0, 0.4e6), min_size=2, max_size=2),
)
times = st.one_of(st.floats(0.0, 2.0), any_float)  # mostly small steps, some backwards or absurd
cycles = st.lists(st.tuples(times, setpoints, st.sampled_from(["none", "estop", "release", "reset"])),
                  max_size=40)  # fmt: skip


def _apply_operator(state, action):
    if action == "estop":
        return set_estop(state, True)
    if action == "release":
        return set_estop(state, False)
    if action == "reset":
        return reset_estop(state)[0]
    return state


@settings(max_examples=150, deadline=None)
@given(cycles, st.sampled_from(list(SafeState)))
def test_output_is_bounded_finite_and_slew_limited(cycle_list, safe_state):
    config = SafetyConfig(LIMITS, 1.0e6, 2.0e6, safe_state=safe_state, base_pressure_pa=0.25e6)
    state = initial_state(config, active=True)
    for now_s, setpoint, action in cycle_list:
        state = _apply_operator(state, action)
        previous_time, previous = state.last_time_s, np.asarray(state.output_pa)
        state, output, _ = step(state, config, now_s, setpoint)
        assert np.all(np.isfinite(output))
        assert np.all(output >= 0.0)
        assert np.all(output <= np.asarray(LIMITS))
        dt = (
            0.0
            if previous_time is None or not math.isfinite(now_s)
            else max(now_s - previous_time, 0.0)
        )
        change = output - previous
        assert np.all(change <= 1.0e6 * dt * (1 + 1e-12) + 1e-6)
        assert np.all(-change <= 2.0e6 * dt * (1 + 1e-12) + 1e-6)


@settings(max_examples=100, deadline=None)
@given(st.lists(any_float, min_size=0, max_size=4))
def test_check_setpoint_never_passes_out_of_range_values(values):
    command, _ = check_setpoint(CONFIG, values)
    if command is not None:
        assert np.all(np.isfinite(command))
        assert np.all((command >= 0.0) & (command <= np.asarray(LIMITS)))


@pytest.mark.parametrize(
    ("setpoint", "event"),
    [
        ([1.0e5], SafetyEvent.REJECTED_SHAPE),
        ([[1.0e5, 1.0e5]], SafetyEvent.REJECTED_SHAPE),
        (["a", "b"], SafetyEvent.REJECTED_SHAPE),
        ([math.nan, 1.0e5], SafetyEvent.REJECTED_NONFINITE),
        ([1.0e5, math.inf], SafetyEvent.REJECTED_NONFINITE),
        ([-1.0, 1.0e5], SafetyEvent.REJECTED_NEGATIVE),
        ([1.0e5, 0.25e6], SafetyEvent.REJECTED_OVER_LIMIT),
    ],
)
def test_bad_setpoint_is_rejected_counted_and_safe_value_used(setpoint, event):
    safety = PressureSafety(CONFIG, active=True)
    safety.step(0.0, [1.0e5, 1.0e5])
    safety.step(1.0, [1.0e5, 1.0e5])
    output, events = safety.step(1.01, setpoint)
    assert events == (event, SafetyEvent.SLEW_LIMITED)
    assert safety.state.count(event) == 1
    np.testing.assert_allclose(output, [1.0e5 - 2.0e6 * 0.01] * 2)  # venting at the fall rate
    assert safety.state.mode is SafetyMode.ACTIVE


def test_over_limit_clips_when_configured():
    config = SafetyConfig(LIMITS, math.inf, math.inf, over_limit=OverLimitPolicy.CLIP)
    safety = PressureSafety(config, active=True)
    safety.step(0.0, None)
    output, events = safety.step(0.1, [0.5e6, 0.1e6])
    np.testing.assert_allclose(output, [0.31e6, 0.1e6])
    assert events == (SafetyEvent.CLIPPED_OVER_LIMIT, SafetyEvent.COMMAND_RESTORED)


def test_slew_limit_uses_real_dt():
    safety = PressureSafety(CONFIG, active=True)
    safety.step(0.0, [0.2e6, 0.2e6])
    output, events = safety.step(0.05, [0.2e6, 0.2e6])
    np.testing.assert_allclose(output, [0.05e6, 0.05e6])
    assert SafetyEvent.SLEW_LIMITED in events


def _tracking(config=CONFIG):
    safety = PressureSafety(config, active=True)
    safety.step(0.0, [0.1e6, 0.1e6])
    safety.step(1.0, [0.1e6, 0.1e6])
    return safety


@pytest.mark.parametrize(
    ("safe_state", "expected"),
    [
        (SafeState.VENT, [0.0, 0.0]),
        (SafeState.HOLD, [0.1e6, 0.1e6]),
        (SafeState.BASE, [0.25e6, 0.2e6]),
    ],
)
def test_watchdog_timeout_goes_to_safe_state(safe_state, expected):
    config = SafetyConfig(
        LIMITS, math.inf, math.inf, safe_state=safe_state, base_pressure_pa=0.25e6
    )
    safety = _tracking(config)
    output, events = safety.step(1.4, None)  # 0.4 s without a command: still tracking
    np.testing.assert_allclose(output, [0.1e6, 0.1e6])
    output, events = safety.step(1.6, None)
    assert SafetyEvent.WATCHDOG_TIMEOUT in events
    assert safety.state.mode is SafetyMode.TIMED_OUT
    np.testing.assert_allclose(output, expected)  # BASE is clipped to each limit


def test_valid_command_recovers_from_timeout():
    safety = _tracking(SafetyConfig(LIMITS, math.inf, math.inf))
    safety.step(2.0, None)
    output, events = safety.step(2.1, [0.15e6, 0.05e6])
    assert events == (SafetyEvent.COMMAND_RESTORED,)
    assert safety.state.mode is SafetyMode.ACTIVE
    np.testing.assert_allclose(output, [0.15e6, 0.05e6])


def test_estop_latches_until_reset_with_input_released():
    safety = _tracking(SafetyConfig(LIMITS, math.inf, math.inf))
    safety.set_estop(True)
    output, _ = safety.step(1.1, [0.1e6, 0.1e6])
    np.testing.assert_allclose(output, [0.0, 0.0])
    assert not safety.reset_estop()  # input still engaged
    safety.set_estop(False)
    output, _ = safety.step(1.2, [0.1e6, 0.1e6])
    assert safety.state.mode is SafetyMode.ESTOP  # released but still latched
    np.testing.assert_allclose(output, [0.0, 0.0])
    assert safety.reset_estop()
    assert safety.state.mode is SafetyMode.TIMED_OUT
    output, _ = safety.step(1.3, [0.1e6, 0.1e6])
    np.testing.assert_allclose(output, [0.1e6, 0.1e6])
    counts = safety.summary(1.3).counts
    assert (counts["estop_latched"], counts["estop_reset_refused"], counts["estop_reset"]) == (
        1,
        1,
        1,
    )


def test_inactive_vents_and_ignores_commands():
    safety = _tracking(SafetyConfig(LIMITS, math.inf, math.inf))
    safety.deactivate()
    output, _ = safety.step(1.1, [0.1e6, 0.1e6])
    np.testing.assert_allclose(output, [0.0, 0.0])
    assert safety.state.mode is SafetyMode.INACTIVE
    safety.activate()
    assert safety.state.mode is SafetyMode.TIMED_OUT  # needs a fresh command
    output, _ = safety.step(1.2, None)
    np.testing.assert_allclose(output, [0.0, 0.0])


def test_time_going_backwards_holds_and_expires_command():
    safety = _tracking(SafetyConfig(LIMITS, math.inf, math.inf))
    output, events = safety.step(0.5, [0.2e6, 0.2e6])
    assert events == (SafetyEvent.TIME_BACKWARDS,)
    np.testing.assert_allclose(output, [0.1e6, 0.1e6])
    output, _ = safety.step(0.6, None)  # stored command expired: safe state (vent)
    np.testing.assert_allclose(output, [0.0, 0.0])


def test_nonfinite_time_is_ignored():
    safety = _tracking()
    before = safety.state
    output, events = safety.step(math.nan, [0.2e6, 0.2e6])
    assert events == (SafetyEvent.TIME_INVALID,)
    assert safety.state.last_time_s == before.last_time_s
    np.testing.assert_allclose(output, before.output_pa)


def test_summary_reports_time_since_valid_command():
    safety = _tracking()
    summary = safety.summary(1.25)
    assert summary.mode is SafetyMode.ACTIVE
    assert summary.time_since_valid_command_s == pytest.approx(0.25)
    assert safety.summary(1.25).counts["slew_limited"] == safety.state.count(
        SafetyEvent.SLEW_LIMITED
    )


def test_initial_state_is_vented_and_inactive():
    state = initial_state(CONFIG)
    assert state.output_pa == (0.0, 0.0)
    assert state.mode is SafetyMode.INACTIVE
    assert activate(state).mode is SafetyMode.TIMED_OUT


def test_limits_are_read_only():
    with pytest.raises(AttributeError):
        CONFIG.max_pressure_pa = (1.0, 1.0)  # type: ignore[misc]
    assert isinstance(CONFIG.max_pressure_pa, tuple)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"max_pressure_pa": (0.3e6, -1.0)}, r"max_pressure_pa\[1\] = -1.0 must be > 0"),
        ({"max_pressure_pa": ()}, "must be a non-empty 1-D list"),
        (
            {"max_pressure_pa": (0.3e6,), "command_timeout_s": 0.0},
            "command_timeout_s = 0.0 must be > 0",
        ),
        ({"max_pressure_pa": (0.3e6,), "rise_rate_pa_per_s": -1.0}, "rise_rate_pa_per_s"),
        ({"max_pressure_pa": (0.3e6,), "base_pressure_pa": math.nan}, r"base_pressure_pa\[0\]"),
        ({"max_pressure_pa": (0.3e6,), "safe_state": "vent"}, "is not a SafeState"),
    ],
)
def test_invalid_config_is_rejected(kwargs, match):
    with pytest.raises(ControlConfigError, match=match):
        SafetyConfig(**kwargs)
