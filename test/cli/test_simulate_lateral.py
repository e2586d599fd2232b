"""``softinduct simulate --protocol lateral``: the bellows joint's §6.4.2 string test."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from softinduct_ros.cli.main import main
from softinduct_ros.cli.simulate import lateral_trials
from softinduct_ros.sim.protocols import lateral_levelled_times_s
from softinduct_ros.sim.runner import Trace


def test_simulate_runs_the_lateral_protocol_on_the_bellows(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "bellows", "--protocol", "lateral", "--duration", "0.3", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["protocol"] == "lateral" and summary["steps"] == 300
    assert summary["lateral_trials"] == []  # no trial is levelled within 0.3 s
    pressures = summary["final_pressure_pa"]
    assert max(pressures) - min(pressures) < 10e3 and 0.05e6 < min(pressures)  # all filling towards P_base


def test_simulate_refuses_the_lateral_protocol_on_the_revolute_bed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "revolute", "--protocol", "lateral", "--duration", "0.1"]) == 1
    assert "lateral protocol is not defined for the revolute bed" in capsys.readouterr().err


def test_lateral_trials_read_the_levelled_samples() -> None:
    """A level plate 14 mm to the side: the constant-curvature reading of the IMU sees ~0 mm."""
    times = np.arange(0.0, lateral_levelled_times_s()[0] + 1.0, 0.5)
    truth = np.zeros((times.size, 2))
    truth[:, 0], truth[:, 1] = 14e-3, math.radians(0.2)
    trace = Trace(times, *(np.zeros((times.size, 4)),) * 5, truth, ("x_mocap", "v_imu"))
    (trial,) = lateral_trials(trace, 0.197)
    v = math.radians(0.2)
    assert trial["x_mocap_m"] == 14e-3 and trial["v_imu_rad"] == v
    assert trial["imu_x_m"] == pytest.approx(0.197 * (1.0 - math.cos(v)) / v, rel=1e-12)
    assert abs(trial["imu_x_m"]) < 0.5e-3
