"""Runs ``benchmarks/bench_ldc1614.py`` on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_ldc1614.py"


def test_ldc_benchmark_runs_and_reports_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("bench_ldc1614", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    results = module.main(["--scans", "20"])
    assert set(results) == {"channels_1", "channels_2", "channels_4"}
    four = results["channels_4"]
    assert (four["transfers_per_scan"], four["minimum_transfers_per_scan"]) == (9, 8)
    assert four["ratio_to_datasheet"] == pytest.approx(1.0)
    assert "datasheet Hz" in capsys.readouterr().out
