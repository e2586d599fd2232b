"""estimation.batch: the block estimators equal JointEstimator.step fed one scan at a time."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from softinduct_ros.estimation.batch import (
    BatchJointEstimator,
    BlockOutput,
    StepwiseJointEstimator,
    batch_reason,
    block_estimator,
)
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import FaultConfig
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.revolute import SEED_NEUTRAL_LENGTHS_M

NAMES = ("muscle_1", "muscle_2")
N = 3000


def _scans(seed: int, mode: JointMode) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """1 kHz stamps with a repeated stamp and a 0.3 s gap; swept inputs with NaN runs, a sensor bias
    switched on and off (fault flags set and cleared), pressures with timeouts (NaN) and vented spells."""
    rng = np.random.default_rng(seed)
    t = 100.0 + np.arange(N) * 1e-3
    t[1500:] += 0.3
    t[700] = t[699]
    phase = np.sin(2 * np.pi * 0.7 * (t - t[0]))
    if mode is JointMode.REVOLUTE:
        angle = 0.3 * phase
        x = np.stack([SEED_NEUTRAL_LENGTHS_M[0] - 0.0254 * angle, SEED_NEUTRAL_LENGTHS_M[1] + 0.0254 * angle], axis=1)
    else:
        x = np.stack([0.29 - 0.01 * 0.3 * phase, 0.29 + 0.01 * 0.3 * phase], axis=1)
    x += rng.normal(0, 2e-5, x.shape)
    x[400:900, 0] += 0.01  # a biased sensor: flagged after persistence_s, cleared after recovery_s
    x[rng.random(N) < 0.02, 1] = np.nan
    x[2000:2010] = np.nan
    pressures = np.column_stack([2e5 + 5e4 * phase, 2e5 - 5e4 * phase])
    pressures[1200:1260] = np.nan  # a pressure timeout
    pressures[2500:2600, 1] = 5e4  # vented: the pressure gate stops judging
    return t, x, pressures


def _config(mode: JointMode = JointMode.REVOLUTE, **changes: object) -> JointEstimatorConfig:
    faults = FaultConfig(persistence_s=0.05, recovery_s=0.2)
    return replace(JointEstimatorConfig(mode, NAMES, faults=faults), **changes)


def _stepwise(config: JointEstimatorConfig, t: np.ndarray, x: np.ndarray, p: np.ndarray) -> list:
    estimator = JointEstimator(config)
    return [estimator.step(ti, xi, pi) for ti, xi, pi in zip(t, x, p)]


def _blocks(estimator: object, t: np.ndarray, x: np.ndarray, p: np.ndarray, sizes: list[int]) -> list[BlockOutput]:
    edges = np.cumsum([0, *sizes])
    return [estimator.run(t[a:b], x[a:b], p[a:b]) for a, b in itertools.pairwise(edges)]


def _assert_equal(expected: list, blocks: list[BlockOutput]) -> None:
    for name in BlockOutput._fields[:9]:
        got = np.concatenate([getattr(b, name) for b in blocks])
        want = np.array([getattr(o, name) for o in expected])
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=name)
        np.testing.assert_array_equal(np.isnan(got), np.isnan(want), err_msg=name)
    statuses = [b.messages[code] for b in blocks for code in b.status]
    assert statuses == [o.status_message for o in expected]


CASES = {
    "revolute compensated": (JointMode.REVOLUTE, {}),
    "revolute uncompensated, butterworth": (JointMode.REVOLUTE, {"butterworth": True, "revolute": replace(
        JointEstimatorConfig(JointMode.REVOLUTE, NAMES).revolute, compensate=False)}),
    "revolute without faults, window 8": (JointMode.REVOLUTE, {"faults": None, "rate_window": 8}),
    "continuum with butterworth": (JointMode.CONTINUUM, {"butterworth": True}),
    "continuum with window 2": (JointMode.CONTINUUM, {"rate_window": 2}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_batch_blocks_equal_the_step_by_step_estimator(case: str) -> None:
    mode, changes = CASES[case]
    config = _config(mode, **changes)
    t, x, p = _scans(1, mode)
    expected = _stepwise(config, t, x, p)
    _assert_equal(expected, _blocks(BatchJointEstimator(config), t, x, p, [1, 2, 997, 1, 499, 1500]))


@pytest.mark.parametrize("case", ["revolute uncompensated, butterworth", "continuum with window 2"])
def test_the_scenario_sets_and_clears_fault_flags(case: str) -> None:
    mode, changes = CASES[case]
    t, x, p = _scans(1, mode)
    healthy = np.array([o.actuator_healthy for o in _stepwise(_config(mode, **changes), t, x, p)])
    flagged = ~healthy & np.isfinite(x)
    assert flagged[450:900].any() and not flagged[1300:1450].any()  # set during the bias, cleared after


@pytest.mark.parametrize("method", [RateMethod.REGRESSION, RateMethod.KALMAN])
def test_other_rate_methods_run_step_by_step_with_the_same_outputs(method: RateMethod) -> None:
    config = _config(rate_method=method, rate_window=10)
    t, x, p = _scans(2, JointMode.REVOLUTE)
    estimator = block_estimator(config)
    assert isinstance(estimator, StepwiseJointEstimator)
    _assert_equal(_stepwise(config, t, x, p), _blocks(estimator, t, x, p, [1000, 2000]))


def test_an_unsupported_configuration_is_refused_by_the_batch_estimator() -> None:
    config = _config(rate_window=9)
    assert "pairwise" in (batch_reason(config) or "")
    with pytest.raises(EstimationConfigError, match="window of 9 > 8 samples.*StepwiseJointEstimator"):
        BatchJointEstimator(config)


def test_an_empty_block_keeps_the_state() -> None:
    config = _config()
    t, x, p = _scans(3, JointMode.REVOLUTE)
    blocks = _blocks(BatchJointEstimator(config), t, x, p, [10, 0, N - 10])
    assert len(blocks[1].position) == 0
    _assert_equal(_stepwise(config, t, x, p), blocks)


def test_stepwise_estimator_of_an_empty_block_has_the_shapes() -> None:
    out = StepwiseJointEstimator(_config()).run(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)))
    assert out.position.shape == (0, 1) and out.actuator_healthy.shape == (0, 2)


def _flickering(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Uncompensated revolute angles whose disagreement wanders around the threshold, NaN bursts, and a
    pressure gate that opens and closes: runs of every kind, of every length, across block ends."""
    rng = np.random.default_rng(seed)
    n = 4000
    t = np.arange(n) * 1e-3
    angle = 0.2 * np.sin(t)
    offset = np.radians(5.0) * (1 + 0.6 * np.sin(7 * t + seed)) + rng.normal(0, 0.01, n)
    x = np.stack([SEED_NEUTRAL_LENGTHS_M[0] - 0.0254 * angle, SEED_NEUTRAL_LENGTHS_M[1] + 0.0254 * (angle + offset)],
                 axis=1)
    x[rng.random((n, 2)) < 0.01] = np.nan
    pressures = np.full((n, 2), 2e5)
    pressures[(np.sin(3 * t + seed) > 0.6), 0] = 5e4
    return t, x, pressures


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batch_monitor_runs_equal_the_step_by_step_monitor_across_random_blocks(seed: int) -> None:
    config = _config(revolute=replace(JointEstimatorConfig(JointMode.REVOLUTE, NAMES).revolute, compensate=False))
    t, x, p = _flickering(seed)
    sizes = np.random.default_rng(seed).integers(1, 700, 40)
    sizes = [*sizes[np.cumsum(sizes) < len(t)].tolist()]
    sizes.append(len(t) - sum(sizes))
    expected = _stepwise(config, t, x, p)
    assert len({o.status_message for o in expected}) > 20  # flags set and cleared many times
    _assert_equal(expected, _blocks(BatchJointEstimator(config), t, x, p, sizes))
