"""The estimators' per-scan float path against the pre-optimisation numpy implementation.

:class:`JointEstimator`, :class:`StreamingButterworth`, :class:`RedundancyMonitor` and
:func:`lengths_from_scan` process a scan on Python floats (numpy's per-call overhead on two to four
values dominated). The references below are the earlier numpy formulation, composed from the public
vectorised functions (:func:`estimate_revolute`, :func:`angle_from_lengths`,
:func:`angle_from_inductances`, :func:`estimate_bellows`, :func:`suspects`, :func:`windowed_rate`,
``scipy.signal.sosfilt``). Long seeded input sequences with NaN, out-of-range and "valid" absurd
inputs, slack (low) pressures, sensor bias steps (fault flags) and irregular time steps must give
bitwise-identical outputs (the moving-average rates included; the regression rate is compared to
1e-12 of its scale because BLAS orders its sums differently).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from softinduct_ros.control.derivatives import DerivativeMethod, windowed_rate
from softinduct_ros.estimation.bellows import estimate_bellows, fit_bellows_calibration
from softinduct_ros.estimation.continuum import angle_from_inductances, angle_from_lengths
from softinduct_ros.estimation.faults import FaultConfig, RedundancyMonitor, suspects
from softinduct_ros.estimation.filters import StreamingButterworth, butterworth_sos
from softinduct_ros.estimation.joint import InputPicker, JointEstimator, JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.lengths import LengthCalibration, LengthStatus, lengths_from_scan
from softinduct_ros.estimation.revolute import RevoluteConfig, estimate_revolute

STEPS = 2000
# The references run the vectorised Eq 5.5 on the absurd 1e300 m inputs too.
pytestmark = pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
RATE_TOLERANCE = 1e-12


class ReferenceButterworth:
    """``sosfilt`` one sample at a time with held per-channel state (settled on the first sample)."""

    def __init__(self, sos: np.ndarray, channels: int) -> None:
        self.sos, self.zi_unit = sos, signal.sosfilt_zi(sos)[:, :, None]
        self.state, self.started = np.zeros((sos.shape[0], 2, channels)), np.zeros(channels, bool)

    def update(self, x: np.ndarray) -> np.ndarray:
        good = np.isfinite(x)
        fresh = good & ~self.started
        if np.any(fresh):
            self.state[:, :, fresh] = self.zi_unit * x[fresh]
        self.started |= good
        out = np.full(x.size, np.nan)
        if np.any(good):
            y, zi = signal.sosfilt(self.sos, x[good][None, :], axis=0, zi=self.state[:, :, good])
            self.state[:, :, good], out[good] = zi, y[0]
        return out


class ReferenceMonitor:
    """Persistence / recovery around the vectorised :func:`suspects`."""

    def __init__(self, n: int, config: FaultConfig) -> None:
        self.config, self.reference, self.since = config, np.full(n, np.nan), np.full(n, np.nan)
        self.agree, self.faulty = math.nan, np.zeros(n, bool)

    def update(self, time_s: float, v: np.ndarray, judge: bool) -> tuple[np.ndarray, float]:
        finite = v[np.isfinite(v)]
        spread = float(np.ptp(finite)) if finite.size else math.nan
        if not judge:
            self.since[:], self.agree, self.reference[:] = np.nan, math.nan, np.nan
            return ~self.faulty, spread
        suspect = suspects(v, self.reference, self.config)
        if np.any(suspect) and np.any(self.faulty) and not np.all(self.faulty):
            suspect = self.faulty.copy()
        self.since = np.where(suspect, np.where(np.isnan(self.since), time_s, self.since), np.nan)
        self.faulty |= suspect & (time_s - self.since >= self.config.persistence_s)
        if np.any(suspect):
            self.agree = math.nan
        else:
            self.reference = np.where(np.isfinite(v), v, self.reference)
            self.agree = time_s if math.isnan(self.agree) else self.agree
            if time_s - self.agree >= self.config.recovery_s:
                self.faulty[:] = False
        return ~self.faulty, spread


class ReferenceEstimator:
    """The numpy pipeline of :class:`JointEstimator` (filter, mode estimate, faults, windowed rate)."""

    def __init__(self, config: JointEstimatorConfig) -> None:
        self.config = config
        sos = butterworth_sos(config.butterworth_order, config.butterworth_cutoff_hz, config.sample_rate_hz)
        self.filter = ReferenceButterworth(sos, len(config.input_names)) if config.butterworth else None
        self.monitor = ReferenceMonitor(2, config.faults) if config.redundant and config.faults else None
        method = DerivativeMethod.REGRESSION if config.rate_method is RateMethod.REGRESSION \
            else DerivativeMethod.MOVING_AVERAGE
        self.method, self.times, self.values = method, deque(maxlen=config.rate_window), deque(maxlen=config.rate_window)

    def step(self, time_s: float, x: np.ndarray, pressures: np.ndarray) -> dict[str, object]:
        x = self.filter.update(x) if self.filter is not None else x
        mode, n = self.config.mode, x.size
        out: dict[str, object] = {"force": np.full(n, np.nan), "stretch": np.full(n, np.nan), "message": ""}
        if mode is JointMode.BELLOWS:
            e = estimate_bellows(self.config.bellows, self.config.input_names, x)
            position, angles, healthy = np.array([e.tip_u, e.tip_v]), np.full(n, np.nan), np.isfinite(x)
            out["halves"], out["offset"] = (e.u_a, e.v_a, e.u_b, e.v_b), (e.lateral_offset_x_m, e.lateral_offset_y_m)
            if e.invalid_components:
                out["message"] = f"components outside calibration or missing: {list(e.invalid_components)}"
        elif mode is JointMode.CONTINUUM_INDUCTANCE:
            e = angle_from_inductances(self.config.continuum_model, x)
            position, angles, healthy = np.array([e.angle_rad]), e.actuator_angle_rad, np.isfinite(x)
        else:
            position, angles, healthy = self._redundant(time_s, x, pressures, out)
        return self._finish(time_s, position, angles, healthy, out)

    def _redundant(self, time_s: float, x: np.ndarray, pressures: np.ndarray, out: dict) -> tuple:
        if self.config.mode is JointMode.REVOLUTE:
            e = estimate_revolute(self.config.revolute, x, pressures)
            out["force"], out["stretch"] = e.force_n, e.stretch_m
        else:
            e = angle_from_lengths(self.config.spine, x)
        angles = np.where(np.abs(e.actuator_angle_rad) <= math.pi, e.actuator_angle_rad, np.nan)
        healthy = np.isfinite(angles)
        if self.monitor is not None:
            judge = self.config.mode is not JointMode.REVOLUTE or \
                not bool(np.any(pressures < self.monitor.config.min_pressure_pa))
            ok, spread = self.monitor.update(time_s, angles, judge)
            if not np.all(ok):
                names = [n for n, good in zip(self.config.input_names, ok) if not good]
                out["message"] = f"redundant sensors disagree by {math.degrees(spread):.1f} deg: {names} flagged"
            healthy &= ok
        fused = float(np.mean(angles[healthy])) if np.any(healthy) else math.nan
        return np.array([fused]), angles, healthy

    def _finish(self, time_s: float, position: np.ndarray, angles: np.ndarray, healthy: np.ndarray,
                out: dict) -> dict[str, object]:
        if not np.all(np.isfinite(position)):
            self.times.clear()
            self.values.clear()
            velocity = np.full(position.size, np.nan)
        else:
            self.times.append(time_s)
            self.values.append(position)
            velocity = windowed_rate(np.array(self.times), np.array(self.values), self.method)
        if not np.all(np.isfinite(position)) and not out["message"]:
            out["message"] = "no valid estimate: inputs invalid or outside the calibrated range"
        return out | {"position": position, "velocity": velocity, "angles": angles, "healthy": healthy}


def _lengths(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Muscle lengths (m) sweeping the stroke with noise, bias steps on muscle 1, NaN and absurd values;
    pressures (Pa) crossing the 0.08 MPa slack gate, with NaN."""
    t = np.arange(n) * 1e-3
    swing = 0.02 * np.sin(2 * np.pi * 0.7 * t)
    x = np.column_stack([0.26 - swing, 0.26 + swing]) + 2e-5 * rng.standard_normal((n, 2))
    x[(t % 0.9) > 0.6, 0] += 0.01  # a biased sensor: the fault monitor flags and clears it
    x[rng.random((n, 2)) < 0.02] = np.nan
    x[rng.random((n, 2)) < 0.003] = 1e300
    p = 1.4e5 + 0.7e5 * np.sin(np.pi * t)[:, None] * np.array([1.0, -1.0])
    p[rng.random((n, 2)) < 0.02] = np.nan
    return x, p


def _times(rng: np.random.Generator, n: int) -> np.ndarray:
    """Stamps at ~1 kHz with repeats (dt = 0), jitter and a few gaps."""
    return np.cumsum(rng.choice([0.0, 1e-3, 1e-3, 1e-3, 1.3e-3, 0.02], size=n))


def _assert_same(ours, ref: dict[str, object], regression: bool, scale: float, position_atol: float = 0.0) -> None:
    np.testing.assert_allclose(ours.position, ref["position"], rtol=0, atol=position_atol)  # NaN where ref is NaN
    np.testing.assert_array_equal(ours.actuator_position, ref["angles"])
    np.testing.assert_array_equal(ours.actuator_healthy, ref["healthy"])
    np.testing.assert_array_equal(ours.actuator_force_n, ref["force"])
    np.testing.assert_array_equal(ours.connection_stretch_m, ref["stretch"])
    np.testing.assert_array_equal(ours.valid, np.isfinite(ref["position"]))
    assert ours.status_message == ref["message"]
    if regression:
        # A position difference d moves the regression slope by up to ~1e3 d/s at 1 ms stamps (1e4: repeats).
        np.testing.assert_allclose(ours.velocity, ref["velocity"], rtol=0,
                                   atol=RATE_TOLERANCE * scale + 1e4 * position_atol)
    else:
        np.testing.assert_array_equal(ours.velocity, ref["velocity"])


def _run(config: JointEstimatorConfig, x: np.ndarray, p: np.ndarray, seed: int, position_atol: float = 0.0) -> int:
    """Feed both pipelines; returns the number of scans with a flagged actuator (coverage check)."""
    ours, ref = JointEstimator(config), ReferenceEstimator(config)
    times = _times(np.random.default_rng(seed), len(x))
    scale = float(np.nanmax(np.abs(x[np.abs(x) < 1e3]))) * 1e4
    flagged = 0
    for t, xi, pi in zip(times, x, p):
        out = ours.step(float(t), xi.tolist(), pi)
        _assert_same(out, ref.step(float(t), xi, pi), config.rate_method is RateMethod.REGRESSION, scale, position_atol)
        flagged += "flagged" in out.status_message
    return flagged


@pytest.mark.parametrize("butterworth", [False, True])
@pytest.mark.parametrize("compensate", [True, False])
def test_revolute_matches_the_numpy_pipeline(butterworth: bool, compensate: bool) -> None:
    x, p = _lengths(np.random.default_rng(1), STEPS)
    config = JointEstimatorConfig(JointMode.REVOLUTE, ("muscle_1", "muscle_2"), butterworth=butterworth,
                                  revolute=RevoluteConfig(compensate=compensate),
                                  faults=FaultConfig(min_pressure_pa=0.08e6, persistence_s=0.02, recovery_s=0.2))
    flagged = _run(config, x, p, 2)
    assert butterworth or flagged > 0  # filtered, the first 1e300 m input saturates the state (both sides)


@pytest.mark.parametrize("method", [RateMethod.MOVING_AVERAGE, RateMethod.REGRESSION])
def test_continuum_lengths_match_the_numpy_pipeline(method: RateMethod) -> None:
    x, p = _lengths(np.random.default_rng(3), STEPS)
    config = JointEstimatorConfig(JointMode.CONTINUUM, ("muscle_1", "muscle_2"), butterworth=True,
                                  rate_method=method, rate_window=10,
                                  faults=FaultConfig(persistence_s=0.02, recovery_s=0.2))
    _run(config, x, p, 4)


def test_continuum_inductance_matches_the_numpy_pipeline() -> None:
    rng = np.random.default_rng(5)
    x = 4.9e-6 + 2.2e-6 * np.sin(np.linspace(0, 20, STEPS))[:, None] * np.array([1.0, -1.0])
    x[rng.random(x.shape) < 0.02] = np.nan
    _run(JointEstimatorConfig(JointMode.CONTINUUM_INDUCTANCE, ("muscle_1", "muscle_2"), butterworth=True),
         x, np.full((STEPS, 2), np.nan), 6)


def test_bellows_matches_the_numpy_pipeline() -> None:
    rng = np.random.default_rng(7)
    parts = {t: rng.uniform(-0.2, 0.2, 400) for t in ("u_a", "v_a", "u_b", "v_b")}
    circuits = {"L_1a": 1e-5 * (1 + 0.8 * parts["v_a"]), "L_2a": 1e-5 * (1 - 0.8 * parts["u_a"]),
                "L_3b": 1e-5 * (1 - 0.8 * parts["v_b"]), "L_4b": 1e-5 * (1 + 0.8 * parts["u_b"])}
    config = JointEstimatorConfig(JointMode.BELLOWS, tuple(circuits), bellows=fit_bellows_calibration(circuits, parts),
                                  rate_method=RateMethod.REGRESSION, rate_window=10)
    x = 1e-5 * (1 + 0.8 * rng.uniform(-0.25, 0.25, (600, 4)))
    x[rng.random(x.shape) < 0.02] = np.nan
    _run(config, x, np.full((600, 2), np.nan), 8, position_atol=1e-14)  # BellowsEstimator: equal to rounding


def test_butterworth_from_rest_equals_sosfilt_of_the_batch() -> None:
    sos = butterworth_sos(3, 10.0, 1000.0)
    x = np.random.default_rng(9).standard_normal((500, 3))
    filt = StreamingButterworth(sos, 3, settle_on_first=False)
    np.testing.assert_array_equal(np.array([filt.update(row) for row in x]), signal.sosfilt(sos, x, axis=0))


def test_three_sensor_monitor_matches_the_reference() -> None:
    rng = np.random.default_rng(10)
    config = FaultConfig(persistence_s=0.01, recovery_s=0.05)
    ours, ref = RedundancyMonitor(3, config), ReferenceMonitor(3, config)
    for i in range(STEPS):
        v = 0.1 * rng.standard_normal(3) + (0.3 if i % 200 > 120 else 0.0) * np.array([1.0, 0.0, 0.0])
        v[rng.random(3) < 0.1] = np.nan
        status = ours.update(i * 1e-3, v, judge=i % 97 != 0)
        healthy, spread = ref.update(i * 1e-3, v, i % 97 != 0)
        np.testing.assert_array_equal(status.healthy, healthy)
        assert status.spread == spread or (math.isnan(status.spread) and math.isnan(spread))


def reference_lengths(calibration: LengthCalibration, names: list[str], inductance: np.ndarray,
                      flags: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[LengthStatus, ...]]:
    """The numpy formulation of Eq 4.2 with validity (the pre-optimisation lengths_from_scan)."""
    index = {name: i for i, name in enumerate(names)}
    n = len(calibration.channel_names)
    value, flag, present = np.full(n, np.nan), np.zeros(n, np.int64), np.zeros(n, bool)
    for k, name in enumerate(calibration.channel_names):
        i = index.get(name, -1)
        if 0 <= i < min(inductance.size, flags.size):
            value[k], flag[k], present[k] = inductance[i], flags[i], True
    low, high = np.asarray(calibration.min_inductance_h), np.asarray(calibration.max_inductance_h)
    margin = calibration.range_margin_fraction * (high - low)
    finite = np.isfinite(value)
    with np.errstate(invalid="ignore"):
        outside = finite & ~((value >= low - margin) & (value <= high + margin))
    codes = (np.where(~present, 8, 0) | np.where(flag != 0, 1, 0) | np.where(present & ~finite, 4, 0)
             | np.where(outside, 2, 0))
    length = np.asarray(calibration.slope_m_per_h) * value + np.asarray(calibration.offset_m)
    return np.where(codes == 0, length, np.nan), codes == 0, tuple(LengthStatus(int(c)) for c in codes)


def test_lengths_from_scan_matches_the_numpy_formulation() -> None:
    rng = np.random.default_rng(11)
    calibration = replace(LengthCalibration(("a", "b", "c"), ("m1", "m2", "m3"), (-1.4e4, -1.5e4, 1.2e4),
                                            (0.33, 0.34, 0.2), (3e-6,) * 3, (7e-6,) * 3), range_margin_fraction=0.05)
    pool = ["a", "b", "c", "spare"]
    for _ in range(STEPS):
        names = list(rng.permutation(pool)[: rng.integers(2, 5)])
        inductance = rng.uniform(2.5e-6, 7.5e-6, len(names) - rng.integers(0, 2))
        inductance[rng.random(inductance.size) < 0.1] = rng.choice([np.nan, np.inf, -np.inf])
        flags = (rng.random(len(names)) < 0.1).astype(np.uint8) * 4
        ours = lengths_from_scan(calibration, names, inductance, flags)
        length, valid, status = reference_lengths(calibration, names, inductance, flags)
        np.testing.assert_array_equal(ours.length_m, length)
        np.testing.assert_array_equal(ours.valid, valid)
        assert ours.status == status


def test_input_picker_matches_input_vector() -> None:
    rng = np.random.default_rng(12)
    wanted = ("b", "a", "missing")
    picker = InputPicker(wanted)
    for _ in range(500):
        names = list(rng.choice(["a", "b", "c", "a"], size=rng.integers(0, 5)))
        values = rng.standard_normal(len(names) + rng.integers(-1, 2)).tolist() if names else []
        valid = (rng.random(len(names)) < 0.8).tolist()
        np.testing.assert_array_equal(picker.pick(names, values, valid),
                                      JointEstimator.input_vector(names, values, valid, wanted))
        np.testing.assert_array_equal(picker.pick(names, values), JointEstimator.input_vector(
            names, values, [True] * len(names), wanted))
