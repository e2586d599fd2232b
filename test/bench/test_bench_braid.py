"""Runs ``softinduct_ros.bench.braid`` on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import braid as module


def test_braid_benchmark_runs_and_reports_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    results = module.main(["--lengths", "3", "--reference-spt", "24"])
    assert results["timing"]["max_relative_discretisation_error"] < 2e-3
    assert results["model"]["sensitivity_h_per_m"] < 0.0 < results["model"]["l_extended_h"]
    assert "model/seed" in capsys.readouterr().out
