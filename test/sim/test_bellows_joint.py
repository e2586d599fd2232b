"""Bellows bed (Ch VI): actuation signs (Eq 6.14), end mass, coil tables and the §6.4.2 case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.models.bellows import JointInductanceTable
from softinduct_ros.sim.bellows_joint import BellowsJoint, imu_rotation_vector, planar_chain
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
