"""Runs ``softinduct_ros.bench.bellows`` on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import bellows as module


def test_bellows_benchmark_runs_and_reports_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    results = module.main(["--pairs", "1", "--poses", "4", "--grid", "6"])
    assert results["reference_vs_fast"]["max_relative_error_fast_vs_reference"] < 1e-6
    assert results["fast_and_table"]["table_max_relative_error"] < 1e-2
    assert "table_s_per_joint_pose_4_channels" in capsys.readouterr().out
