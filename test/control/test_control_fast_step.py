"""The controllers' per-cycle float path against the pre-optimisation numpy implementation.

The revolute and rate controllers (and :func:`control_step`) compute a cycle on Python floats.
The references below are the earlier numpy formulation, composed from the public vectorised
functions (:func:`compensated_errors_rad`, :func:`pid_step`, :func:`windowed_rate`,
:func:`pressure_for_force_pa`, :func:`delta_pressure_step`, :func:`continuum_pressures_pa`,
:func:`bellows_pressures_pa`, :func:`fallback_command`). Seeded sequences with NaN feedback,
invalid flags, dt = 0 and non-finite dt, saturating references and slack forces must give the
same commands: bitwise for the revolute modes (moving-average rates), to 1e-12 of the pressure
scale for the rate modes (their regression rate is summed by BLAS in its own order).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from softinduct_ros.control.bellows import bellows_pressures_pa
from softinduct_ros.control.configuration import (
    ControlInput,
    ControllerMode,
    build_controller,
    control_step,
    controller_configs,
    controller_parameters,
)
from softinduct_ros.control.continuum import continuum_pressures_pa
from softinduct_ros.control.derivatives import DerivativeMethod, windowed_rate
from softinduct_ros.control.loop import ControllerStatus, fallback_command
from softinduct_ros.control.pid import PidState, pid_step
from softinduct_ros.control.rate import RateGains, delta_pressure_step
from softinduct_ros.control.revolute import FeedbackSource, compensated_errors_rad
from softinduct_ros.estimation.configuration import force_polynomials
from softinduct_ros.models.mckibben import pressure_for_force_pa

STEPS = 1500
# The reference's vectorised Eq 5.3 divides the nan_to_num'ed infinite lengths too.
pytestmark = pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
RATE_TOLERANCE = 1e-12


class ReferenceWindow:
    """``windowed_rate`` over a deque of numpy samples."""

    def __init__(self, window: int, method: DerivativeMethod) -> None:
        self.method, self.times, self.values = method, deque(maxlen=window), deque(maxlen=window)

    def update(self, time_s: float, value: object) -> np.ndarray:
        self.times.append(time_s)
        self.values.append(np.asarray(value, dtype=float))
        return windowed_rate(np.array(self.times), np.array(self.values), self.method)

    def reset(self) -> None:
        self.times.clear()
        self.values.clear()


class ReferenceRevolute:
    """Both revolute controllers (Eq 5.8 and the joint-level scheme) in the numpy formulation."""

    def __init__(self, mode: ControllerMode, values: dict) -> None:
        self.mode, self.config = mode, controller_configs(values)[mode]
        self.polynomials = force_polynomials(values)
        self.window = ReferenceWindow(self.config.derivative_window, DerivativeMethod.MOVING_AVERAGE)
        floor = lambda c: c.replace(output_min=max(c.output_min, 0.0))
        self.pids = (floor(self.config.pid),) if mode is ControllerMode.REVOLUTE_PID else \
            (self.config.joint_pid, floor(self.config.preload_pid))
        self.time_s, self.states, self.last = 0.0, (PidState(), PidState()), (np.zeros(2), ControllerStatus.OK)

    def pressures(self, forces: np.ndarray, lengths: np.ndarray) -> np.ndarray | None:
        values = np.array([float(pressure_for_force_pa(self.polynomials[i], forces[i], lengths[i],
                                                       max_pressure_pa=self.config.max_pressure_pa).pressure_pa)
                           for i in range(2)])
        return np.clip(values, 0.0, self.config.max_pressure_pa) if np.all(np.isfinite(values)) else None

    def fallback(self) -> tuple[np.ndarray, ControllerStatus]:
        neutral = self.pressures(np.full(2, self.config.preload_n), np.asarray(self.config.geometry.neutral_length_m))
        self.window.reset()
        self.last = fallback_command(self.config.invalid_input, self.last[0], np.zeros(2) if neutral is None else neutral)
        return self.last

    def step(self, reference: float, feedback: ControlInput, dt_s: float) -> tuple[np.ndarray, ControllerStatus]:
        lengths, forces = np.asarray(feedback.lengths_m, float), np.asarray(feedback.forces_n, float)
        valid = feedback.valid and bool(np.all(np.isfinite(lengths)) and np.all(np.isfinite(forces)))
        lengths, forces, angle = np.nan_to_num(lengths), np.nan_to_num(forces), float(feedback.position[0])
        if dt_s == 0.0:
            return self.last[0], ControllerStatus.ZERO_DT
        if self.config.feedback is FeedbackSource.ENCODER:
            errors = np.full(2, reference - angle) if math.isfinite(angle) else None
        else:
            errors = compensated_errors_rad(self.config.geometry, reference, lengths, forces)
        if not math.isfinite(dt_s) or not math.isfinite(reference) or errors is None or not valid:
            return self.fallback()
        self.time_s += dt_s
        desired, pending = self.control(errors, forces, dt_s)
        pressure = self.pressures(desired, lengths)
        if pressure is None:
            return self.fallback()
        self.states, self.last = pending, (pressure, ControllerStatus.OK)
        return self.last

    def control(self, errors: np.ndarray, forces: np.ndarray, dt_s: float) -> tuple[np.ndarray, tuple]:
        preload = self.config.preload_n
        if self.mode is ControllerMode.REVOLUTE_PID:
            rates = self.window.update(self.time_s, errors)
            steps = [pid_step(s, self.pids[0], sign * e, None, dt_s, preload, sign * r)
                     for s, sign, e, r in zip(self.states, (1.0, -1.0), errors, rates)]
            return np.array([out for _, out, _ in steps]), (steps[0][0], steps[1][0])
        error = float(np.mean(errors))
        rate = float(self.window.update(self.time_s, error))
        joint, u, _ = pid_step(self.states[0], self.pids[0], error, None, dt_s, 0.0, rate)
        loop, common, _ = pid_step(self.states[1], self.pids[1], preload - float(np.min(forces)), None, dt_s, preload)
        return np.array([common + 2.0 * max(u, 0.0), common + 2.0 * max(-u, 0.0)]), (joint, loop)


class ReferenceRate:
    """The continuum and bellows rate controllers in the numpy formulation."""

    def __init__(self, mode: ControllerMode, values: dict) -> None:
        self.config = controller_configs(values)[mode]
        bellows = mode is ControllerMode.BELLOWS_RATE
        self.gains = RateGains(self.config.pressure_per_angle_pa_per_rad, self.config.kp_per_s, self.config.kd,
                               self.config.delta_limit_pa) if bellows else \
            RateGains(1.0 / self.config.angle_per_pressure_rad_per_pa, self.config.rate_gain_per_s, 0.0,
                      self.config.delta_limit_pa)
        self.map = (lambda d: bellows_pressures_pa(self.config, d)) if bellows else \
            (lambda d: continuum_pressures_pa(self.config, float(d[0])))
        self.window = ReferenceWindow(self.config.derivative_window if bellows else 2, DerivativeMethod.REGRESSION)
        self.delta, self.time_s = np.zeros(2 if bellows else 1), 0.0
        self.last = (np.zeros(4 if bellows else 2), ControllerStatus.OK)

    def step(self, reference: np.ndarray, feedback: ControlInput, dt_s: float) -> tuple[np.ndarray, ControllerStatus]:
        if dt_s == 0.0:
            return self.last[0], ControllerStatus.ZERO_DT
        finite = np.all(np.isfinite(reference)) and np.all(np.isfinite(feedback.position))
        if not math.isfinite(dt_s) or not finite or not feedback.valid:
            self.window.reset()
            self.last = fallback_command(self.config.invalid_input, self.last[0], self.map(np.zeros_like(self.delta)))
            return self.last
        self.time_s += dt_s
        error = reference - feedback.position
        self.delta = delta_pressure_step(self.delta, error, self.window.update(self.time_s, error), dt_s, self.gains)
        self.last = (self.map(self.delta), ControllerStatus.OK)
        return self.last


def _revolute_values(feedback: str, policy: str) -> dict:
    return controller_parameters({"feedback": feedback, "invalid_input": policy, "revolute.preload_n": 10.0})


def _inputs(rng: np.random.Generator, joints: int) -> list[tuple[np.ndarray, ControlInput, float]]:
    """References stepping across +-0.8 rad (saturating), noisy feedback with NaN / invalid cycles,
    lengths around the neutral ones, forces from slack (0 N) to high, dt of 4 ms with 0 and NaN."""
    cycles = []
    for i in range(STEPS):
        reference = np.full(joints, 0.8 * math.sin(i / 150.0) + (0.3 if i % 400 > 200 else 0.0))
        position = reference + 0.05 * rng.standard_normal(joints)
        lengths = np.array([0.23618, 0.24164]) + 0.01 * rng.standard_normal(2)
        forces = rng.uniform(-2.0, 60.0, 2)
        if rng.random() < 0.03:
            position[0] = np.nan
        if rng.random() < 0.03:
            lengths[rng.integers(2)] = rng.choice([np.nan, np.inf])
        dt_s = float(rng.choice([0.004, 0.004, 0.004, 0.0, 0.0035, np.nan], p=[0.3, 0.3, 0.3, 0.04, 0.05, 0.01]))
        cycles.append((reference, ControlInput(position, bool(rng.random() > 0.02), lengths, forces), dt_s))
    return cycles


@pytest.mark.parametrize("mode", [ControllerMode.REVOLUTE_PID, ControllerMode.REVOLUTE_JOINT])
@pytest.mark.parametrize("feedback", ["estimate", "ground_truth"])
@pytest.mark.parametrize("policy", ["hold", "neutral", "vent"])
def test_revolute_matches_the_numpy_controller(mode: ControllerMode, feedback: str, policy: str) -> None:
    values = _revolute_values(feedback, policy)
    ours, ref = build_controller(mode, values), ReferenceRevolute(mode, values)
    statuses = set()
    for reference, fb, dt_s in _inputs(np.random.default_rng([len(mode.value), len(feedback), len(policy)]), 1):
        command = control_step(mode, ours, reference, fb, dt_s)
        pressure, status = ref.step(float(reference[0]), fb, dt_s)
        np.testing.assert_array_equal(command.pressure_pa, pressure)
        assert command.status is status
        statuses.add(status)
    assert ControllerStatus.OK in statuses and ControllerStatus.ZERO_DT in statuses and len(statuses) == 3


@pytest.mark.parametrize("mode", [ControllerMode.CONTINUUM_RATE, ControllerMode.BELLOWS_RATE])
@pytest.mark.parametrize("kd", [0.0, 0.1])
def test_rate_controllers_match_the_numpy_controller(mode: ControllerMode, kd: float) -> None:
    values = controller_parameters({"mode": mode.value, "bellows.kd": kd, "invalid_input": "neutral"})
    ours, ref = build_controller(mode, values), ReferenceRate(mode, values)
    scale = values["bellows.max_pressure_pa"] if mode is ControllerMode.BELLOWS_RATE else values["continuum.max_pressure_pa"]
    for reference, fb, dt_s in _inputs(np.random.default_rng(int(kd * 10) + len(mode.value)), mode.joint_count):
        command = control_step(mode, ours, reference, fb, dt_s)
        pressure, status = ref.step(reference, fb, dt_s)
        np.testing.assert_allclose(command.pressure_pa, pressure, rtol=0, atol=RATE_TOLERANCE * scale)
        assert command.status is status
