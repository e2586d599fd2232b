"""The in-process runner: open loop, closed loop through the controller hook, errors."""

from __future__ import annotations

import numpy as np
import pytest

from softinduct_ros.sim.errors import SimConfigError, SimError
from softinduct_ros.sim.muscle import MuscleTables
from softinduct_ros.sim.plant import Observation
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, schedule_for
from softinduct_ros.sim.revolute import RevoluteJoint
from softinduct_ros.sim.runner import RunOptions, run


def test_closed_loop_controller_reaches_its_target(muscle_tables: MuscleTables) -> None:
    """A crude encoder-feedback P controller on the pressure difference (controller hook)."""
    calls: list[float] = []

    def controller(observation: Observation) -> np.ndarray:
        calls.append(observation.time_s)
        error = 0.3 - observation.truth("alpha_encoder")
        delta = float(np.clip(0.3e6 * error, -0.1e6, 0.1e6))
        return np.array([0.18e6 + delta, 0.18e6 - delta])

    bed = RevoluteJoint(seed=0, tables=muscle_tables)
    result = run(bed, None, RunOptions(control_period_s=4e-3, duration_s=4.0), controller=controller)
    assert len(calls) == pytest.approx(1000, abs=2)
    assert result.final.truth("alpha") == pytest.approx(0.3, abs=0.1)


def test_schedule_loads_are_applied(muscle_tables: MuscleTables) -> None:
    bed = RevoluteJoint(seed=0, tables=muscle_tables)
    schedule = schedule_for(BedKind.REVOLUTE, ProtocolKind.VERIFICATION, bed.max_pressure_pa)
    run(bed, schedule, RunOptions(duration_s=0.01))
    assert bed.load_torque_n_m == 0.0
    assert len(schedule.loads) == 3


def test_controller_with_a_wrong_shape_is_an_error(muscle_tables: MuscleTables) -> None:
    bed = RevoluteJoint(seed=0, tables=muscle_tables)
    with pytest.raises(SimError, match="shape"):
        run(bed, None, RunOptions(duration_s=0.01), controller=lambda _obs: [0.0, 0.0, 0.0])


def test_run_needs_a_schedule_or_a_controller(muscle_tables: MuscleTables) -> None:
    with pytest.raises(SimConfigError, match="schedule"):
        run(RevoluteJoint(seed=0, tables=muscle_tables), None, RunOptions(duration_s=1.0))
