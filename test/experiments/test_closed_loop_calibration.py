"""Calibration of the simulated beds from their sweeps (calibrate_bed) and its parameter files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from softinduct_ros.cli.simulate import default_params_file
from softinduct_ros.experiments.calibrate_bed import (
    calibrate,
    calibration_parameters,
    collect_sweep,
    read_parameters,
    verify,
    write_parameters,
)
from softinduct_ros.experiments.errors import ExperimentConfigError, ExperimentError
from softinduct_ros.models.mckibben import ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION
from softinduct_ros.sim.protocols import BedKind, ProtocolKind
from softinduct_ros.sim.revolute import RevoluteConfig as PlantConfig


def test_a_short_continuum_sweep_fits_eq_5_11_and_eq_5_13() -> None:
    data = collect_sweep(BedKind.CONTINUUM, ProtocolKind.CALIBRATION, seed=0, duration_s=40.0)
    calibration = calibrate(BedKind.CONTINUUM, data)
    assert calibration.continuum_model is not None and calibration.feedforward is not None
    a_cp, _ = calibration.feedforward
    assert math.degrees(a_cp) * 1e6 == pytest.approx(597.0, rel=0.25)  # Table 5.4: 597 deg/MPa
    check = collect_sweep(BedKind.CONTINUUM, ProtocolKind.VERIFICATION, seed=1, duration_s=20.0)
    assert verify(calibration, check)["angle_rms_rad"] < math.radians(1.17)  # Table 5.5's residual


def test_a_sweep_shorter_than_100_samples_is_refused() -> None:
    with pytest.raises(ExperimentError, match="100"):
        collect_sweep(BedKind.CONTINUUM, ProtocolKind.CALIBRATION, duration_s=1.0)


def test_the_revolute_calibration_recovers_the_plants_geometry() -> None:
    calibration = read_parameters(default_params_file(BedKind.REVOLUTE), BedKind.REVOLUTE)
    assert calibration.revolute is not None
    plant = PlantConfig()
    assert calibration.revolute.neutral_lengths_m == pytest.approx(tuple(plant.neutral_lengths_m), abs=2e-3)
    compliance = [c.compliance_m_per_n for c in calibration.revolute.calibrations]
    # Table 5.1 (the plant's): 0.0547 and 0.110 mm/N; the braid's non-linearity biases the fit low.
    assert 0.0 < compliance[0] < 1.2 * ACTUATOR_1_CALIBRATION.compliance_m_per_n
    assert 0.0 < compliance[1] < 1.2 * ACTUATOR_2_CALIBRATION.compliance_m_per_n


@pytest.mark.parametrize("kind", [BedKind.REVOLUTE, BedKind.CONTINUUM, BedKind.BELLOWS])
def test_params_files_round_trip(kind: BedKind, tmp_path: Path) -> None:
    calibration = read_parameters(default_params_file(kind), kind)
    path = tmp_path / "copy.yaml"
    write_parameters(path, calibration_parameters(calibration))
    assert calibration_parameters(read_parameters(path, kind)) == calibration_parameters(calibration)


def test_a_params_file_of_another_bed_is_refused() -> None:
    with pytest.raises(ExperimentConfigError, match="not a bellows calibration"):
        read_parameters(default_params_file(BedKind.CONTINUUM), BedKind.BELLOWS)

