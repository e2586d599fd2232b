"""Scripted sequences: the seed's durations, pressure maps (Eqs 5.12, 6.14) and limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models.bellows import JointInductanceTable
from softinduct_ros.sim.bellows_joint import BellowsJoint
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.protocols import (
    LATERAL_FORCE_N,
    LATERAL_TRIAL_S,
    BedKind,
    LevellingOperator,
    ProtocolKind,
    Schedule,
    bellows_pressures_pa,
    continuum_pressures_pa,
    lateral_levelled_times_s,
    operator_for,
    protocols_of,
    schedule_for,
)
from softinduct_ros.sim.runner import RunOptions, run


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
    for protocol in protocols_of(BedKind.REVOLUTE):
        assert schedule_for(BedKind.REVOLUTE, protocol, 0.31e6).commands_pa.max() <= 0.31e6 + 1e-6


def test_schedule_rejects_decreasing_times() -> None:
    with pytest.raises(SimConfigError, match="increase"):
        Schedule(np.array([0.0, 1.0, 0.5]), np.zeros((3, 2)))


def test_lateral_protocol_pulls_and_releases_the_string_three_times() -> None:
    schedule = schedule_for(BedKind.BELLOWS, ProtocolKind.LATERAL, 0.41e6)
    forces = [event.load["lateral_force_n"] for event in schedule.loads]
    releases = [event.time_s for event in schedule.loads if event.load["lateral_force_n"] == 0.0]
    assert max(forces) == LATERAL_FORCE_N and forces.count(LATERAL_FORCE_N) == 3
    assert len(releases) == 3 and schedule.duration_s == 3 * LATERAL_TRIAL_S
    assert all(t < release for t, release in zip(lateral_levelled_times_s(), releases, strict=True))
    np.testing.assert_allclose(schedule.commands_pa, 0.2e6)  # Delta P = 0: the operator does the levelling


@pytest.mark.parametrize("bed", [BedKind.REVOLUTE, BedKind.CONTINUUM])
def test_lateral_protocol_is_the_bellows_joints_only(bed: BedKind) -> None:
    assert operator_for(bed, ProtocolKind.LATERAL) is None
    with pytest.raises(SimConfigError, match="lateral protocol is not defined for the " + bed.value):
        schedule_for(bed, ProtocolKind.LATERAL, 0.31e6)


def test_levelling_operator_leaves_a_level_plate_displaced_about_14_mm(bellows_table: JointInductanceTable) -> None:
    """§6.4.2: the string pulls the end towards bellows 1, the operator levels it by the IMU: ~14 mm."""
    bed = BellowsJoint(seed=4, inductance_table=bellows_table)
    schedule = schedule_for(BedKind.BELLOWS, ProtocolKind.LATERAL, bed.max_pressure_pa)
    operator = operator_for(BedKind.BELLOWS, ProtocolKind.LATERAL)
    result = run(bed, schedule, RunOptions(duration_s=20.0, trace_period_s=0.1), controller=operator)
    assert isinstance(operator, LevellingOperator) and operator.delta_3_pa < -10e3
    final = result.final
    assert abs(math.degrees(final.truth("v_imu"))) < 0.3
    assert final.truth("x_mocap") == pytest.approx(14e-3, abs=3e-3)


def test_levelling_operator_rejects_a_negative_gain() -> None:
    with pytest.raises(SimConfigError, match="positive gain"):
        LevellingOperator(gain_pa_per_rad=-1.0)
