"""Valve flow (ISO 6358), chamber dynamics, limits and the seed's flow-limited bandwidth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.pneumatics import (
    ATMOSPHERE_PA,
    PneumaticChannels,
    PneumaticConfig,
    iso6358_mass_flow_kg_per_s,
    measure_pressure_pa,
)

MUSCLE_VOLUME_M3 = 80e-6


def test_flow_is_choked_below_the_critical_ratio() -> None:
    flow = iso6358_mass_flow_kg_per_s(6e5, np.array([0.5e5, 1.5e5]), 1e-9, 0.3)
    assert flow[0] == pytest.approx(flow[1])
    assert flow[0] == pytest.approx(1e-9 * 1.185 * 6e5)


def test_flow_falls_to_zero_at_equal_pressures_and_reverses() -> None:
    flow = iso6358_mass_flow_kg_per_s(np.array([3e5, 3e5, 2e5]), np.array([2.9e5, 3e5, 3e5]), 1e-9, 0.3)
    assert flow[0] > 0.0 and flow[1] == 0.0 and flow[2] < 0.0


def test_flow_is_continuous_at_the_critical_ratio() -> None:
    below, above = iso6358_mass_flow_kg_per_s(1e5, np.array([0.3e5 - 1.0, 0.3e5 + 1.0]), 1e-9, 0.3)
    assert below == pytest.approx(above, rel=1e-6)


def _drive(channels: PneumaticChannels, command: float, seconds: float) -> np.ndarray:
    history = []
    for _ in range(round(seconds / 1e-3)):
        history.append(channels.step(np.array([command]), np.array([MUSCLE_VOLUME_M3]), np.zeros(1), 1e-3)[0])
    return np.array(history)


def test_pressure_settles_at_the_setpoint() -> None:
    history = _drive(PneumaticChannels(PneumaticConfig(), 1), 0.2e6, 2.0)
    assert history[-1] == pytest.approx(0.2e6, abs=2e3)


def test_pressure_never_exceeds_the_relief_limit_for_an_excessive_command() -> None:
    config = PneumaticConfig()
    channels = PneumaticChannels(config, 1)
    command = channels.clip_command(np.array([1e6]))
    history = _drive(channels, float(command[0]), 2.0)
    assert command[0] == config.max_pressure_pa
    assert history.max() <= config.relief_pressure_pa


def test_non_finite_command_vents() -> None:
    assert PneumaticChannels(PneumaticConfig(), 2).clip_command([math.nan, -5.0]) == [0.0, 0.0]


def test_four_hertz_swing_is_flow_limited_like_the_seed() -> None:
    """§4.2.3.2: a 0.013-0.33 MPa command at 4 Hz only swung the pressure by ~0.06 MPa."""
    channels = PneumaticChannels(PneumaticConfig(max_pressure_pa=0.34e6, relief_pressure_pa=0.35e6), 1)
    _drive(channels, 0.17e6, 1.0)
    swing = []
    for k in range(2000):
        command = 0.1715e6 + 0.1585e6 * math.sin(2 * math.pi * 4.0 * k * 1e-3)
        swing.append(channels.step(np.array([command]), np.array([MUSCLE_VOLUME_M3]), np.zeros(1), 1e-3)[0])
    peak_to_peak = np.ptp(swing[1000:])
    assert 0.02e6 < peak_to_peak < 0.15e6


def test_transducer_saturates_at_its_range() -> None:
    reading = measure_pressure_pa(np.array([0.5e6, -1e4]), 0.0, 0.41e6, np.random.default_rng(0))
    assert reading.tolist() == [0.41e6, 0.0]


def test_relief_below_max_is_rejected() -> None:
    with pytest.raises(SimConfigError, match="relief_pressure_pa"):
        PneumaticConfig(max_pressure_pa=0.3e6, relief_pressure_pa=0.2e6)


def test_atmosphere_constant_is_standard() -> None:
    assert ATMOSPHERE_PA == 101_325.0
