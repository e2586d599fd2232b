"""Per-message cost of the pure cores the graph runs once per scan or cycle (issue #10).

The ``calibration``, ``joint_estimator`` and ``controller`` nodes each call one core function per
message: :func:`~softinduct_ros.estimation.lengths.lengths_from_scan` (Eq 4.2),
:meth:`~softinduct_ros.estimation.joint.JointEstimator.step` and
:func:`~softinduct_ros.control.configuration.control_step`. At 1 kHz sensing their sum must stay
well below 1 ms per scan on one core. This times each on seeded synthetic inputs (best of
``repeats`` runs, microseconds per call): the estimator in the modes revolute (the graph's
configuration: 10 Hz Butterworth, fault detection with the pressure gate, compliance
compensation, 5-point moving-average rate), continuum (Eq 5.10), continuum_inductance (Eq 5.11)
and bellows (Eq 6.2 with a calibration fitted on synthetic data), and the controllers
revolute_pid, revolute_joint, continuum_rate and bellows_rate with their seed defaults. The
bellows composition is also timed alone, the vectorised reference
:func:`~softinduct_ros.estimation.bellows.estimate_bellows` against the per-scan
:class:`~softinduct_ros.estimation.bellows.BellowsEstimator` on the same scans in the same run,
with the speed-up and the largest difference of their outputs.

Run: ``.venv/bin/python -m softinduct_ros.bench.pipeline [steps]``.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from softinduct_ros.control.configuration import (
    ControlInput,
    ControllerMode,
    build_controller,
    control_step,
    controller_parameters,
)
from softinduct_ros.estimation.bellows import (
    BELLOWS_TARGETS,
    BellowsCalibration,
    BellowsEstimator,
    estimate_bellows,
    fit_bellows_calibration,
)
from softinduct_ros.estimation.configuration import config_from_parameters, estimator_parameters
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan

__all__ = ["CONTROLLER_MODES", "ESTIMATOR_MODES", "estimator_config", "main", "run"]

ESTIMATOR_MODES = ("revolute", "continuum", "continuum_inductance", "bellows")
CONTROLLER_MODES = (ControllerMode.REVOLUTE_PID, ControllerMode.REVOLUTE_JOINT, ControllerMode.CONTINUUM_RATE,
                    ControllerMode.BELLOWS_RATE)
_BELLOWS_CHANNELS = ("L_1a", "L_2a", "L_3b", "L_4b")


def _bellows_calibration() -> BellowsCalibration:
    """Table 6.3 two-sensor models fitted on synthetic circuits (each linear in its own component)."""
    rng = np.random.default_rng(0)
    parts = {t: rng.uniform(-0.2, 0.2, 300) for t in BELLOWS_TARGETS}
    signs = {"L_1a": ("v_a", 1.0), "L_2a": ("u_a", -1.0), "L_3b": ("v_b", -1.0), "L_4b": ("u_b", 1.0)}
    return fit_bellows_calibration({c: 1e-5 * (1 + s * 0.8 * parts[t]) for c, (t, s) in signs.items()}, parts)


def estimator_config(mode: str) -> JointEstimatorConfig:
    """The estimator of ``mode`` as the module docstring configures it."""
    if mode == "bellows":
        return JointEstimatorConfig(JointMode.BELLOWS, _BELLOWS_CHANNELS, bellows=_bellows_calibration(),
                                    rate_method=RateMethod.REGRESSION, rate_window=10)
    overrides = {"mode": mode, "butterworth": mode == "revolute", "fault_detection": True}
    return config_from_parameters(estimator_parameters(overrides))


def _best_us(action: Callable[[int], Any], steps: int, repeats: int, setup: Callable[[], Any]) -> float:
    best = math.inf
    for _ in range(repeats):
        setup()
        started = time.perf_counter()
        for i in range(steps):
            action(i)
        best = min(best, (time.perf_counter() - started) / steps)
    return best * 1e6


def _swing(steps: int) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(steps) * 1e-3
    return t, np.sin(2 * np.pi * 0.5 * t)


def _bellows_scans(swing: np.ndarray) -> list[list[float]]:
    return (1e-5 * (1 + 0.1 * np.column_stack([swing, -swing, swing, -swing]))).tolist()


def _estimator_us(mode: str, steps: int, repeats: int) -> float:
    config = estimator_config(mode)
    t, swing = _swing(steps)
    if mode in ("revolute", "continuum"):
        x = np.column_stack([0.25 - 0.01 * swing, 0.25 + 0.01 * swing]).tolist()
    elif mode == "continuum_inductance":
        x = np.column_stack([4.9e-6 + 1e-6 * swing, 4.9e-6 - 1e-6 * swing]).tolist()
    else:
        x = _bellows_scans(swing)
    pressures = np.column_stack([1.5e5 + 5e4 * swing, 1.5e5 - 5e4 * swing]).tolist()
    state: dict[str, JointEstimator] = {}
    return _best_us(lambda i: state["e"].step(float(t[i]), x[i], pressures[i]), steps, repeats,
                    lambda: state.update(e=JointEstimator(config)))


def _bellows_estimate(steps: int, repeats: int) -> dict[str, float]:
    """``estimate_bellows`` (reference) vs ``BellowsEstimator.estimate`` (per scan): us per call, ratio, error."""
    calibration = _bellows_calibration()
    scans, fast = _bellows_scans(_swing(steps)[1]), BellowsEstimator(calibration, _BELLOWS_CHANNELS)
    reference_us = _best_us(lambda i: estimate_bellows(calibration, _BELLOWS_CHANNELS, scans[i]), steps, repeats,
                            lambda: None)
    fast_us = _best_us(lambda i: fast.estimate(scans[i]), steps, repeats, lambda: None)
    difference = max(abs(a - b) for scan in scans for a, b in zip(
        estimate_bellows(calibration, _BELLOWS_CHANNELS, scan)[:8], fast.estimate(scan)[:8]))
    return {"reference_us": reference_us, "fast_us": fast_us, "speedup": reference_us / fast_us,
            "max_abs_difference": difference}


def _controller_us(mode: ControllerMode, steps: int, repeats: int) -> float:
    values = controller_parameters({"mode": mode.value})
    rng = np.random.default_rng(1)
    references = [np.full(mode.joint_count, 0.3 * math.sin(i * 1e-3)) for i in range(steps)]
    feedback = [ControlInput(references[i] + 0.01 * rng.standard_normal(mode.joint_count), True,
                             np.array([0.23618, 0.24164]) + 1e-3 * rng.standard_normal(2), np.array([12.0, 11.0]))
                for i in range(steps)]
    state: dict[str, Any] = {}
    return _best_us(lambda i: control_step(mode, state["c"], references[i], feedback[i], 0.004), steps, repeats,
                    lambda: state.update(c=build_controller(mode, values)))


def _lengths_us(steps: int, repeats: int) -> float:
    names = ("muscle_1", "muscle_2")
    calibration = LengthCalibration(names, names, (-14.68e3,) * 2, (0.333628,) * 2, (2.96e-6,) * 2, (6.88e-6,) * 2)
    channels = ["muscle_1", "muscle_2", "spare_1", "spare_2"]
    inductance, flags = np.array([4.9e-6, 4.8e-6, 4.0e-6, 4.0e-6]), np.zeros(4, np.uint8)
    return _best_us(lambda _: lengths_from_scan(calibration, channels, inductance, flags), steps, repeats,
                    lambda: None)


def run(steps: int = 3000, repeats: int = 3) -> dict[str, Any]:
    """Microseconds per call of each core (best of ``repeats`` runs of ``steps`` calls)."""
    return {
        "steps": steps, "repeats": repeats, "load_average": os.getloadavg()[0],
        "estimator_us": {mode: _estimator_us(mode, steps, repeats) for mode in ESTIMATOR_MODES},
        "controller_us": {mode.value: _controller_us(mode, steps, repeats) for mode in CONTROLLER_MODES},
        "lengths_from_scan_us": _lengths_us(steps, repeats),
        "bellows_estimate": _bellows_estimate(steps, repeats),
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Print the figures; argument ``[steps]`` per run."""
    args = list(sys.argv[1:] if argv is None else argv)
    result = run(int(args[0]) if args else 3000)
    print(f"per-message core cost, best of {result['repeats']} x {result['steps']} calls "
          f"(load average {result['load_average']:.2f})")
    for mode, us in result["estimator_us"].items():
        print(f"  JointEstimator.step {mode:<22} {us:7.1f} us")
    for mode, us in result["controller_us"].items():
        print(f"  control_step {mode:<29} {us:7.1f} us")
    print(f"  lengths_from_scan {'':<24} {result['lengths_from_scan_us']:7.1f} us")
    bellows = result["bellows_estimate"]
    print(f"  estimate_bellows (reference) {'':<13} {bellows['reference_us']:7.1f} us")
    print(f"  BellowsEstimator.estimate {'':<16} {bellows['fast_us']:7.1f} us  ({bellows['speedup']:.1f}x, "
          f"max |difference| {bellows['max_abs_difference']:.1e})")
    return result


if __name__ == "__main__":
    main()
