"""Code <-> frequency <-> inductance conversions, checked against hand-written formulas."""

import math

import numpy as np
import pytest

from softinduct_ros.ldc1614.conversion import (
    code_to_frequency_hz,
    code_to_inductance_h,
    frequency_to_code,
    inductance_per_code_h,
    inductance_to_code,
    inductance_to_frequency_hz,
    parallel_resistance_ohm,
    quality_factor,
)


def test_seed_tank_frequency() -> None:
    # 6.88 uH with 390 pF + 4 pF: f = 1 / (2 pi sqrt(L C)) by hand.
    expected = 1.0 / (2.0 * math.pi * math.sqrt(6.88e-6 * 394e-12))
    assert inductance_to_frequency_hz(6.88e-6, 394e-12) == pytest.approx(expected, rel=1e-12)


def test_code_to_frequency_uses_fin_fref_and_offset() -> None:
    f = code_to_frequency_hz(0x1000000, 2, 40e6, offset=0x1000)
    assert f == pytest.approx(2 * 40e6 * (0x1000000 / 2**28 + 0x1000 / 2**16))


def test_frequency_code_round_trip_vectorised() -> None:
    codes = np.array([1, 12345, 0x0ABCDEF, 0xFFFFFFF])
    f = code_to_frequency_hz(codes, 3, 43.4e6, 17)
    np.testing.assert_allclose(frequency_to_code(f, 3, 43.4e6, 17), codes, rtol=0, atol=1e-6)


def test_inductance_code_round_trip_per_channel() -> None:
    inductance = np.array([6.88e-6, 10e-6, 2.96e-6, 20e-6])
    capacitance = np.array([394e-12, 104e-12, 394e-12, 224e-12])
    codes = inductance_to_code(inductance, capacitance, 1, 43.4e6)
    np.testing.assert_allclose(code_to_inductance_h(codes, capacitance, 1, 43.4e6), inductance, rtol=1e-12)


def test_inductance_per_code_matches_finite_difference() -> None:
    code = float(inductance_to_code(6.88e-6, 394e-12, 1, 43.4e6))
    step = abs(code_to_inductance_h(code + 1, 394e-12, 1, 43.4e6) - code_to_inductance_h(code, 394e-12, 1, 43.4e6))
    assert inductance_per_code_h(6.88e-6, 394e-12, 1, 43.4e6) == pytest.approx(step, rel=1e-5)


def test_tank_rp_and_q() -> None:
    # Seed Smart Braid: 6.88 uH, 390 pF, 0.3 ohm.
    assert parallel_resistance_ohm(6.88e-6, 390e-12, 0.3) == pytest.approx(6.88e-6 / (0.3 * 390e-12))
    omega = 2 * math.pi * inductance_to_frequency_hz(6.88e-6, 390e-12)
    assert quality_factor(6.88e-6, 390e-12, 0.3) == pytest.approx(omega * 6.88e-6 / 0.3)  # seed Eq 3.7
