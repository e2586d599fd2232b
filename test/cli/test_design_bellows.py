"""Tests of ``softinduct design bellows`` (seed Ch VI)."""

from __future__ import annotations

import json
import sys
import types

import pytest

from softinduct_ros.cli.main import main
from softinduct_ros.models import bellows

SEED_CIRCUIT = bellows.SEED_JOINT.circuit(bellows.Half.PROXIMAL)


def _run_json(capsys: pytest.CaptureFixture[str], *options: str) -> dict:
    assert main(["design", "bellows", "--json", *options]) == 0
    return json.loads(capsys.readouterr().out)


def test_defaults_are_the_seed_circuit(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys)
    circuit = bellows.BellowsCircuit(**{**SEED_CIRCUIT.__dict__, "section_length_m": 12 * SEED_CIRCUIT.pitch_m,
                                        "first_coil_arc_m": SEED_CIRCUIT.pitch_m / 2})
    assert result["turns"] == [1] + [2] * 10 + [1]
    assert result["inductance_h"] == pytest.approx(float(bellows.bent_circuit_inductance(circuit, 0.0, 0.0)), rel=1e-9)


def test_bending_towards_the_bellows_has_positive_sensitivity(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys, "--bend-deg", "20", "--bend-dir-deg", "0")
    assert result["dl_dtheta_h_per_rad"] > 0.0


def test_sensitivity_matches_a_finite_difference_of_the_inductance(capsys: pytest.CaptureFixture[str]) -> None:
    sensitivity = _run_json(capsys, "--bend-deg", "20")["dl_dtheta_h_per_rad"]
    low = _run_json(capsys, "--bend-deg", "19.9")["inductance_h"]
    high = _run_json(capsys, "--bend-deg", "20.1")["inductance_h"]
    assert sensitivity == pytest.approx((high - low) / (0.2 * 3.141592653589793 / 180), rel=1e-4)


def test_capacitance_gives_the_lc_resonant_frequency(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run_json(capsys, "--capacitance", "100e-12")
    expected = 1.0 / (2 * 3.141592653589793 * (result["inductance_h"] * 100e-12) ** 0.5)
    assert result["resonant_frequency_hz"] == pytest.approx(expected, rel=1e-12)


def test_missing_ldc_timing_module_is_reported_not_raised(capsys: pytest.CaptureFixture[str],
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "softinduct_ros.ldc1614.timing", None)
    assert "unavailable" in _run_json(capsys, "--capacitance", "100e-12")["ldc1614"]


def test_ldc_timing_suggestion_is_included_when_available(capsys: pytest.CaptureFixture[str],
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []

    class _Suggestion:
        def as_dict(self) -> dict:
            return {"rcount": 1234}

    def _suggest(frequency_hz: float, quality_factor: float, **kwargs: float) -> _Suggestion:
        calls.append((frequency_hz, quality_factor))
        return _Suggestion()

    fake = types.SimpleNamespace(suggest_channel_settings=_suggest)
    monkeypatch.setitem(sys.modules, "softinduct_ros.ldc1614.timing", fake)
    result = _run_json(capsys, "--capacitance", "100e-12")
    assert result["ldc1614"] == {"rcount": 1234}
    assert calls == [(result["resonant_frequency_hz"], result["quality_factor"])]


def test_table_output_names_the_inductance(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design", "bellows", "--coils", "4", "--turns", "1,2,2,1"]) == 0
    assert "inductance_h" in capsys.readouterr().out


@pytest.mark.parametrize(("options", "match"), [
    (["--coils", "3", "--turns", "1,2"], "--turns lists 2 coils but --coils is 3"),
    (["--pitch", "-0.01"], "pitch_m = -0.01 must be a positive"),
    (["--wire-radius", "0.005"], "not below the pitch"),
    (["--bend-deg", "89"], "coils would touch"),
    (["--capacitance", "0"], "--capacitance 0.0 F must be positive"),
])
def test_impossible_designs_are_errors(capsys: pytest.CaptureFixture[str], options: list[str], match: str) -> None:
    assert main(["design", "bellows", *options]) == 1
    assert match in capsys.readouterr().err
