"""``softinduct design braid`` (seed Ch III-IV)."""

from __future__ import annotations

import json
import math

import pytest

from softinduct_ros.cli.main import main

# Fast discretisation: these tests check the command, not the model's convergence.
BASE = ["design", "braid", "--segments-per-turn", "8"]
CORE_KEYS = {"inductance_h", "resistance_ohm", "quality_factor", "sensitivity_h_per_m"}
LDC_KEYS = {"fin_divider", "fref_divider", "rcount", "settlecount", "idrive_codes", "rp_ohm"}


def _run_json(capsys: pytest.CaptureFixture[str], *extra: str) -> dict:
    assert main([*BASE, *extra, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_has_core_figures_without_tank(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys)
    assert CORE_KEYS <= result.keys()
    assert "resonant_frequency_hz" not in result


def test_default_state_is_seed_muscle_fully_extended(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys)
    assert result["length_m"] == pytest.approx(0.29, rel=1e-9)
    assert result["excitation_frequency_hz"] == pytest.approx(30e3)


def test_json_with_capacitance_has_resonance_and_ldc_settings(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys, "--capacitance", "390e-12")
    assert CORE_KEYS | {"resonant_frequency_hz", "ldc1614"} <= result.keys()
    assert LDC_KEYS <= result["ldc1614"].keys()


def test_resonance_uses_tank_plus_parasitic_capacitance(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys, "--capacitance", "390e-12", "--parasitic-capacitance", "10e-12")
    expected = 1.0 / (2.0 * math.pi * math.sqrt(result["inductance_h"] * 400e-12))
    assert result["resonant_frequency_hz"] == pytest.approx(expected, rel=1e-9)


def test_parallel_wiring_divides_inductance_by_m_squared(capsys: pytest.CaptureFixture[str]) -> None:
    series = _run_json(capsys, "--fibers", "4")
    parallel = _run_json(capsys, "--fibers", "4", "--wiring", "parallel")
    assert series["inductance_h"] / parallel["inductance_h"] == pytest.approx(16.0, rel=1e-9)


def test_human_readable_output_is_a_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--capacitance", "390e-12"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Smart Braid sensor")
    assert "inductance_h" in out and "ldc1614:" in out


def test_infeasible_design_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--beta-deg", "-85"]) == 1
    assert "Eqs 2.26-2.29" in capsys.readouterr().err


def test_invalid_eta_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--eta", "1.5"]) == 1
    assert "ERROR: eta = 1.5 is outside" in capsys.readouterr().err


def test_capacitance_and_frequency_are_exclusive(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([*BASE, "--capacitance", "1e-10", "--frequency", "1e6"])
    assert exit_info.value.code == 2
    assert "not allowed with" in capsys.readouterr().err
