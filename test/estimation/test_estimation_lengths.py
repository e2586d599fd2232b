"""Per-channel inductance -> length with validity (Eq 4.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.fits import ModelKind, fit_model
from softinduct_ros.estimation.lengths import SEED_EQ_4_2, LengthCalibration, LengthStatus, lengths_from_scan


def test_eq_4_2_length_at_the_ends_of_the_stroke() -> None:
    result = lengths_from_scan(SEED_EQ_4_2, ["muscle_1"], [6.88e-6], [0])
    assert result.length_m[0] == pytest.approx(-14.68e6 * 6.88e-6 * 1e-3 + 0.333628)
    assert result.valid[0]


@pytest.mark.parametrize(("names", "inductance", "flags", "status"), [
    (["muscle_1"], [2.0e-6], [0], LengthStatus.OUT_OF_RANGE),
    (["muscle_1"], [5.0e-6], [2], LengthStatus.SENSOR_ERROR),
    (["muscle_1"], [math.nan], [0], LengthStatus.NON_FINITE),
    (["other"], [5.0e-6], [0], LengthStatus.MISSING_CHANNEL),
])
def test_invalid_inputs_give_nan_and_a_reason(names: list[str], inductance: list[float], flags: list[int],
                                              status: LengthStatus) -> None:
    result = lengths_from_scan(SEED_EQ_4_2, names, inductance, flags)
    assert not result.valid[0]
    assert math.isnan(result.length_m[0])
    assert result.status[0] == status


def test_channels_are_matched_by_name_not_position() -> None:
    cal = LengthCalibration(("a", "b"), ("m1", "m2"), (1e3, 2e3), (0.0, 0.0), (1e-6, 1e-6), (9e-6, 9e-6))
    result = lengths_from_scan(cal, ["b", "a"], [2e-6, 3e-6], [0, 0])
    np.testing.assert_allclose(result.length_m, [3e-3, 4e-3])


def test_from_models_and_parameter_round_trip() -> None:
    x = np.linspace(3e-6, 6e-6, 30)
    model = fit_model(ModelKind.LINEAR, x, -14.68e3 * x + 0.33, input_names=["ch0"], target_name="m1",
                      input_units=["H"], target_unit="m")
    cal = LengthCalibration.from_models(["m1"], [model])
    assert cal.slope_m_per_h[0] == pytest.approx(-14.68e3)
    assert LengthCalibration.from_parameters(cal.to_parameters()) == cal


def test_mismatched_parameter_sizes_are_refused() -> None:
    with pytest.raises(EstimationConfigError, match="slope_m_per_h has 1 entries for 2"):
        LengthCalibration(("a", "b"), ("m1", "m2"), (1.0,), (0.0, 0.0), (1e-6, 1e-6), (2e-6, 2e-6))
