"""Revolute bed (Ch V §5.2): equilibria, signs, force balance, passivity, slack, limits, determinism."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import fsolve

from softinduct_ros.models.mckibben import physical_force_n
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.muscle import MuscleTables
from softinduct_ros.sim.plant import Observation, SimStatus
from softinduct_ros.sim.revolute import RevoluteConfig, RevoluteJoint


def _settle(bed: RevoluteJoint, command: list[float], seconds: float = 3.0) -> Observation:
    observation = bed.observe()
    for _ in range(round(seconds / 1e-3)):
        observation = bed.step(command, 1e-3)
    return observation


@pytest.fixture
def bed(muscle_tables: MuscleTables) -> RevoluteJoint:
    return RevoluteJoint(seed=1, tables=muscle_tables)


def test_equal_pressures_without_load_rest_near_zero(bed: RevoluteJoint) -> None:
    observation = _settle(bed, [0.2e6, 0.2e6], 5.0)
    assert abs(math.degrees(observation.truth("alpha"))) < 5.0
    assert abs(observation.truth_velocity[0]) < math.radians(0.1)


@pytest.mark.parametrize(("command", "sign"), [([0.25e6, 0.15e6], 1.0), ([0.15e6, 0.25e6], -1.0)])
def test_pressure_difference_moves_the_joint_towards_the_stronger_muscle(
    bed: RevoluteJoint, command: list[float], sign: float
) -> None:
    rest = _settle(bed, [0.2e6, 0.2e6]).truth("alpha")
    moved = _settle(bed, command).truth("alpha")
    assert sign * (moved - rest) > math.radians(10.0)


def test_static_angle_matches_the_force_balance(muscle_tables: MuscleTables) -> None:
    muscles = tuple(replace(m, friction_fraction=0.0, friction_floor_n=0.0) for m in RevoluteConfig().muscles)
    config = replace(RevoluteConfig(), muscles=muscles, load_torque_n_m=0.3)
    bed = RevoluteJoint(config, seed=0, tables=MuscleTables(muscles))
    observation = _settle(bed, [0.24e6, 0.17e6], 4.0)
    pressure = observation.true_pressure_pa
    r, k = config.pulley_radius_m, 1.0 / np.array(config.compliance_m_per_n)
    neutral = config.neutral_lengths_m

    def residual(x: np.ndarray) -> np.ndarray:
        l1, l2, alpha = x
        force = [m.force_efficiency * physical_force_n(max(p - m.threshold_pressure_pa, 0.0), length, m.geometry)
                 for m, p, length in zip(muscles, pressure, (l1, l2), strict=True)]
        t1, t2 = k[0] * (neutral[0] - l1 - r * alpha), k[1] * (r * alpha - (l2 - neutral[1]))
        return np.array([force[0] - t1, force[1] - t2, r * (t1 - t2) + config.load_torque_n_m])

    l1, l2, alpha = fsolve(residual, [neutral[0], neutral[1], 0.0], xtol=1e-12)
    assert observation.truth("alpha") == pytest.approx(alpha, abs=math.radians(0.2))
    assert observation.actuator_length_m == pytest.approx([l1, l2], abs=2e-4)


def test_no_spontaneous_motion_without_input(bed: RevoluteJoint) -> None:
    observation = _settle(bed, [0.0, 0.0], 2.0)
    assert observation.truth("alpha") == 0.0
    assert observation.status & SimStatus.CABLE_SLACK


def test_slack_cable_cannot_push(bed: RevoluteJoint) -> None:
    """Vented muscles and a positive load: only muscle 2's passive stretch holds the joint."""
    bed.set_load(load_torque_n_m=0.65)
    observation = _settle(bed, [0.0, 0.0])
    assert observation.truth("alpha") > math.radians(5.0)
    assert observation.truth("cable_tension_1") == 0.0
    assert observation.truth("cable_tension_2") * bed.config.pulley_radius_m == pytest.approx(0.65, rel=0.02)
    assert observation.status & SimStatus.CABLE_SLACK


def test_load_torque_turns_the_joint_its_way(bed: RevoluteJoint) -> None:
    rest = _settle(bed, [0.2e6, 0.2e6]).truth("alpha")
    bed.set_load(load_torque_n_m=0.65)
    assert _settle(bed, [0.2e6, 0.2e6]).truth("alpha") > rest + math.radians(2.0)


def test_pressures_never_exceed_the_limit(bed: RevoluteJoint) -> None:
    peak = 0.0
    for _ in range(1500):
        observation = bed.step([1e6, 0.5e6], 1e-3)
        peak = max(peak, float(observation.true_pressure_pa.max()))
    assert observation.status & SimStatus.COMMAND_CLIPPED
    assert peak <= bed.config.pneumatics.relief_pressure_pa


def test_encoder_reads_in_counts_of_0_036_degrees(bed: RevoluteJoint) -> None:
    observation = _settle(bed, [0.25e6, 0.15e6], 1.0)
    counts = observation.truth("alpha_encoder") / math.radians(0.036)
    assert counts == pytest.approx(round(counts), abs=1e-9)
    assert observation.truth("alpha_encoder") == pytest.approx(observation.truth("alpha"), abs=math.radians(0.036))


def test_same_seed_gives_identical_runs(muscle_tables: MuscleTables) -> None:
    runs = [_settle(RevoluteJoint(seed=7, tables=muscle_tables), [0.22e6, 0.18e6], 0.5) for _ in range(2)]
    assert np.array_equal(runs[0].pressure_pa, runs[1].pressure_pa)
    other = _settle(RevoluteJoint(seed=8, tables=muscle_tables), [0.22e6, 0.18e6], 0.5)
    assert not np.array_equal(runs[0].pressure_pa, other.pressure_pa)


def test_config_rejects_a_nonsense_neutral_contraction() -> None:
    with pytest.raises(SimConfigError, match="neutral_contraction"):
        RevoluteConfig(neutral_contraction=0.9)
