"""Bellows bed (Ch VI): actuation signs (Eq 6.14), end mass, coil tables, the §6.4.2 case and coil play."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models.bellows import JointInductanceTable
from softinduct_ros.sim.bellows_joint import BellowsConfig, BellowsJoint, imu_rotation_vector, planar_chain
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.plant import Observation
from softinduct_ros.sim.protocols import bellows_pressures_pa


@pytest.fixture
def bed(bellows_table: JointInductanceTable) -> BellowsJoint:
    return BellowsJoint(seed=3, inductance_table=bellows_table)


def _hold(bed: BellowsJoint, delta_2: float, delta_3: float, seconds: float = 3.0) -> Observation:
    command = bellows_pressures_pa(delta_2, delta_3)
    observation = bed.observe()
    for _ in range(round(seconds / 1e-3)):
        observation = bed.step(command, 1e-3)
    return observation


@pytest.mark.parametrize(("delta_2", "delta_3", "name"), [(0.04e6, 0.0, "u_imu"), (0.0, 0.04e6, "v_imu")])
def test_pressure_differences_actuate_u_and_v_positively(
    bed: BellowsJoint, delta_2: float, delta_3: float, name: str
) -> None:
    assert _hold(bed, delta_2, delta_3).truth(name) > math.radians(10.0)


def test_end_mass_reduces_the_bend(bed: BellowsJoint) -> None:
    light = _hold(bed, 0.0, 0.05e6).truth("v_imu")
    bed.set_load(end_mass_kg=9.0)
    heavy = _hold(bed, 0.0, 0.05e6).truth("v_imu")
    assert 0.2 * light < heavy < 0.7 * light


def test_coils_see_the_bend(bed: BellowsJoint) -> None:
    straight = _hold(bed, 0.0, 0.0, 1.0).coil_inductance_h
    bent = _hold(bed, 0.0, 0.05e6).coil_inductance_h
    assert bent[0] > straight[0]  # bellows 1 shortens (Eq 6.3): its coils move closer together
    assert np.all(np.isfinite(bent))


def test_coil_channels_are_named_after_the_seed_circuits(bed: BellowsJoint) -> None:
    assert bed.channel_names == ("L_1a", "L_2a", "L_3b", "L_4b")  # §6.4.1; circuit i on bellows i
    assert bed.actuator_names == ("bellows_1", "bellows_2", "bellows_3", "bellows_4")


def test_planar_chain_of_a_straight_joint_is_a_straight_line() -> None:
    chain = planar_chain(np.array(0.0), np.array(0.0), 0.1, 0.38)
    assert chain.tolist() == pytest.approx([0.0, 0.2, 0.0, 0.39, 0.0, 0.58])


def test_imu_reads_back_a_constant_curvature_rotation() -> None:
    from softinduct_ros.models.bellows import section_transform

    rotation = section_transform(0.2, -0.3, 0.197)[:3, :3]
    assert imu_rotation_vector(rotation) == pytest.approx((0.2, -0.3))


def test_lateral_displacement_is_invisible_to_the_imu(bed: BellowsJoint) -> None:
    """§6.4.2: pull the end towards bellows 1 and level it with Delta P_3: ~14 mm offset, IMU level."""
    bed.set_load(lateral_force_n=130.0)
    delta_3 = 0.0
    for _ in range(30):  # the operator levels the end by watching the IMU (integral action)
        observation = _hold(bed, 0.0, delta_3, 0.25)
        delta_3 -= 0.7 * bed.config.calibration_slope_pa_per_rad * observation.truth("v_imu")
    observation = _hold(bed, 0.0, delta_3, 1.0)
    v_imu, x = observation.truth("v_imu"), observation.truth("x_mocap")
    cc_offset = bed.config.geometry.cable_length_m * (1.0 - math.cos(v_imu)) / max(abs(v_imu), 1e-9)
    assert abs(math.degrees(v_imu)) < 0.3
    assert abs(cc_offset) < 1e-3  # what a constant-curvature reading of the IMU predicts
    assert x > 10e-3
    assert observation.truth("v_b") == pytest.approx(-observation.truth("v_a"), rel=0.2)


def _sweep_v(bed: BellowsJoint, period_s: float = 12.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half a slow sine of Delta P_3 (up to its peak and back to zero): true v_a, L_1a and v_imu per ms."""
    rows = []
    for k in range(round(0.5 * period_s / 1e-3)):
        observation = bed.step(bellows_pressures_pa(0.0, 0.05e6 * math.sin(2 * math.pi * k * 1e-3 / period_s)), 1e-3)
        rows.append((observation.truth("v_a"), observation.coil_inductance_h[0], observation.truth("v_imu")))
    return tuple(np.array(column) for column in zip(*rows))  # type: ignore[return-value]


def _branches_at(v_a: np.ndarray, values: np.ndarray, at_rad: float) -> tuple[float, float]:
    """``values`` at true ``v_a = at_rad`` on the way up and on the way down (linear interpolation)."""
    peak = int(np.argmax(v_a))
    up = float(np.interp(at_rad, v_a[:peak + 1], values[:peak + 1]))
    down = float(np.interp(at_rad, v_a[peak:][::-1], values[peak:][::-1]))
    return up, down


def _play_bed(table: JointInductanceTable, play_rad: float) -> BellowsJoint:
    return BellowsJoint(BellowsConfig(coil_play_rad=play_rad), seed=3, inductance_table=table)


def test_without_coil_play_the_coils_read_the_true_bends(bellows_table: JointInductanceTable) -> None:
    bed = _play_bed(bellows_table, 0.0)
    observation = _hold(bed, 0.02e6, 0.05e6, 1.0)
    assert bed.coil_pose == bed.pose
    assert np.array_equal(observation.coil_inductance_h, bellows_table.inductances(*bed.pose))  # bit for bit


def test_coil_play_leaves_the_dynamics_and_the_instruments_alone(bellows_table: JointInductanceTable) -> None:
    ideal, played = _play_bed(bellows_table, 0.0), _play_bed(bellows_table, 0.02)
    for bed in (ideal, played):
        observation = _hold(bed, 0.02e6, 0.05e6, 1.0)
        assert np.all(np.isfinite(observation.coil_inductance_h))
    assert np.array_equal(ideal.observe().truth_position, played.observe().truth_position)
    assert not np.allclose(ideal.observe().coil_inductance_h, played.observe().coil_inductance_h, rtol=1e-4)
    assert np.max(np.abs(np.subtract(played.coil_pose, played.pose))) <= 0.02 + 1e-12


def test_coil_play_makes_the_inductance_two_valued_over_an_up_and_down_sweep(
    bellows_table: JointInductanceTable
) -> None:
    v_a, inductance, imu = _sweep_v(_play_bed(bellows_table, 0.02))
    slope = float(np.polyfit(v_a, inductance, 1)[0])  # H/rad, L_1a grows with v_a
    up, down = _branches_at(v_a, inductance, 0.1)
    imu_up, imu_down = _branches_at(v_a, imu, 0.1)
    assert (down - up) / slope == pytest.approx(2 * 0.02, rel=0.25)  # the coils lag by w either way
    assert abs(imu_down - imu_up) < math.radians(0.3)  # its 100 Hz sampling and noise only


def test_without_coil_play_the_sweep_is_single_valued(bellows_table: JointInductanceTable) -> None:
    v_a, inductance, _ = _sweep_v(_play_bed(bellows_table, 0.0))
    slope = float(np.polyfit(v_a, inductance, 1)[0])
    up, down = _branches_at(v_a, inductance, 0.1)
    assert abs(down - up) / slope < 0.002


def test_reset_straightens_what_the_coils_see(bellows_table: JointInductanceTable) -> None:
    bed = _play_bed(bellows_table, 0.02)
    _hold(bed, 0.0, 0.05e6, 1.0)
    bed.reset()
    assert bed.coil_pose == bed.pose == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("play_rad", [-0.01, math.nan, 0.5])
def test_invalid_coil_play_is_refused(play_rad: float) -> None:
    with pytest.raises(SimConfigError, match=r"BellowsConfig.coil_play_rad = .* must lie in \[0, 0.2\]"):
        BellowsConfig(coil_play_rad=play_rad)
