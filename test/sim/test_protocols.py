"""Scripted sequences: the seed's durations, pressure maps (Eqs 5.12, 6.14) and limits."""

from __future__ import annotations

import numpy as np
import pytest

from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.protocols import (
    BedKind,
    ProtocolKind,
    Schedule,
    bellows_pressures_pa,
    continuum_pressures_pa,
    schedule_for,
)


def test_eq_5_12_keeps_the_base_pressure_on_the_idle_muscle() -> None:
    assert continuum_pressures_pa(np.array([0.04e6, -0.03e6])).tolist() == [[0.09e6, 0.05e6], [0.05e6, 0.08e6]]


def test_eq_6_14_orders_the_bellows() -> None:
    assert bellows_pressures_pa(0.01e6, 0.02e6).tolist() == pytest.approx([0.18e6, 0.21e6, 0.22e6, 0.19e6])


def test_continuum_calibration_ramps_five_times_in_ten_minutes() -> None:
    schedule = schedule_for(BedKind.CONTINUUM, ProtocolKind.CALIBRATION, 0.2e6)
    delta = np.array([np.subtract(*schedule.command_at(t)) for t in np.arange(0.0, 600.0, 1.0)])
    assert schedule.duration_s == 600.0
    assert delta.max() == pytest.approx(0.1e6) and delta.min() == pytest.approx(-0.1e6)
    assert np.count_nonzero(np.diff(np.sign(np.diff(delta))) < 0) == 5


def test_bellows_calibration_runs_eleven_minutes_per_mass() -> None:
    schedule = schedule_for(BedKind.BELLOWS, ProtocolKind.CALIBRATION, 0.41e6)
    assert [event.load["end_mass_kg"] for event in schedule.loads] == [0.0, 2.3, 4.5, 6.8, 9.0]
    assert schedule.duration_s == pytest.approx(5 * 660.0, abs=1.0)
    assert schedule.commands_pa.max() <= 0.41e6


@pytest.mark.parametrize("bed", list(BedKind))
def test_verification_differs_from_calibration(bed: BedKind) -> None:
    calibration = schedule_for(bed, ProtocolKind.CALIBRATION, 0.31e6)
    verification = schedule_for(bed, ProtocolKind.VERIFICATION, 0.31e6)
    assert not np.allclose(calibration.command_at(37.0), verification.command_at(37.0))


def test_revolute_commands_respect_the_limit() -> None:
    for protocol in ProtocolKind:
        assert schedule_for(BedKind.REVOLUTE, protocol, 0.31e6).commands_pa.max() <= 0.31e6 + 1e-6


def test_schedule_rejects_decreasing_times() -> None:
    with pytest.raises(SimConfigError, match="increase"):
        Schedule(np.array([0.0, 1.0, 0.5]), np.zeros((3, 2)))
