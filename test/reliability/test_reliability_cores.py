"""Property tests of the pure cores under the fault classes of the node tests (in-process).

Extends test/control/test_control_safety.py (which covers ``control.safety.step``): the length
calibration, the joint estimator step and the revolute controllers get arbitrary floats
(NaN, inf, negative, huge), wrong array lengths and mismatched names; they never raise on data
and never pass off a wrong value as valid.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softinduct_ros.control.revolute import (
    RevoluteGeometry,
    RevoluteJointConfig,
    RevoluteJointController,
    RevolutePidConfig,
    RevolutePidController,
)
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan

NAMES = ("muscle_1", "muscle_2")
CALIBRATION = LengthCalibration(NAMES, NAMES, (-14.68e3, -14.68e3), (0.333628, 0.333628), (2.96e-6, 2.96e-6),
                                (6.88e-6, 6.88e-6))
MAX_PRESSURE_PA = 0.31e6

any_float = st.floats(allow_nan=True, allow_infinity=True)
names = st.lists(st.sampled_from([*NAMES, "x", ""]), max_size=4)
float_lists = st.lists(any_float, max_size=4)


@given(names, float_lists, st.lists(st.integers(0, 255), max_size=4))
def test_lengths_from_any_scan_are_valid_only_when_in_range_and_unflagged(channel_names, inductance, flags) -> None:
    estimate = lengths_from_scan(CALIBRATION, channel_names, inductance, flags)
    assert estimate.length_m.shape == estimate.valid.shape == (2,)
    for k, name in enumerate(NAMES):
        if not estimate.valid[k]:
            assert math.isnan(estimate.length_m[k])
            continue
        i = channel_names.index(name)
        assert flags[i] == 0 and 2.96e-6 - 0.1e-6 <= inductance[i] <= 6.88e-6 + 0.1e-6
        assert 0.23 < estimate.length_m[k] < 0.30


@settings(max_examples=200)
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@given(st.lists(st.tuples(any_float, st.tuples(any_float, any_float), st.tuples(any_float, any_float)),
                min_size=1, max_size=12))
def test_joint_estimator_is_invalid_rather_than_wrong(steps) -> None:
    estimator = JointEstimator(JointEstimatorConfig(JointMode.REVOLUTE, NAMES))
    for time_s, lengths_m, pressures_pa in steps:
        out = estimator.step(time_s, lengths_m, pressures_pa)
        assert out.position.shape == out.valid.shape == (1,)
        if out.valid[0]:
            assert math.isfinite(out.position[0]) and abs(out.position[0]) <= math.pi


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_huge_valid_length_gives_an_invalid_estimate_not_a_huge_angle() -> None:
    estimator = JointEstimator(JointEstimatorConfig(JointMode.REVOLUTE, NAMES))
    out = estimator.step(1.0, (1e300, 0.24), (1e5, 1e5))
    assert not out.valid[0] or abs(out.position[0]) <= math.pi


def _force_to_pressure(_index: int, force_n: float, _length_m: float) -> float:
    return 1.0e3 * force_n


GEOMETRY = RevoluteGeometry(neutral_length_m=(0.23618, 0.24164))
CONTROLLERS = (lambda: RevolutePidController(RevolutePidConfig(geometry=GEOMETRY), _force_to_pressure),
               lambda: RevoluteJointController(RevoluteJointConfig(geometry=GEOMETRY), _force_to_pressure))
pairs = st.tuples(any_float, any_float)


@settings(max_examples=150)
@given(st.sampled_from(CONTROLLERS), st.lists(st.tuples(any_float, pairs, pairs, st.floats(0.0, 1.0), st.booleans()),
                                              min_size=1, max_size=12))
def test_revolute_controllers_output_stays_finite_and_within_limits(build, cycles) -> None:
    controller = build()
    for reference, lengths, forces, dt_s, valid in cycles:
        command = controller.update(reference, lengths, forces, dt_s, valid)
        pressure = np.asarray(command.pressure_pa)
        assert np.all(np.isfinite(pressure)) and np.all((pressure >= 0.0) & (pressure <= MAX_PRESSURE_PA))
