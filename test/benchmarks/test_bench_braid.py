"""Runs ``benchmarks/bench_braid.py`` on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_braid.py"


def test_braid_benchmark_runs_and_reports_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("bench_braid", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    results = module.main(["--lengths", "3", "--reference-spt", "24"])
    assert results["timing"]["max_relative_discretisation_error"] < 2e-3
    assert results["model"]["sensitivity_h_per_m"] < 0.0 < results["model"]["l_extended_h"]
    assert "model/seed" in capsys.readouterr().out
