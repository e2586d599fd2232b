"""Runs ``softinduct_ros.bench.ldc1614`` on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import ldc1614 as module


def test_ldc_benchmark_runs_and_reports_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    results = module.main(["--scans", "20"])
    assert set(results) == {"channels_1", "channels_2", "channels_4"}
    four = results["channels_4"]
    assert (four["transfers_per_scan"], four["minimum_transfers_per_scan"]) == (9, 8)
    assert four["ratio_to_datasheet"] == pytest.approx(1.0)
    assert "datasheet Hz" in capsys.readouterr().out
