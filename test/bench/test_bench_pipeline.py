"""softinduct_ros.bench.pipeline runs on a tiny configuration and returns every figure."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import pipeline as module


def test_bench_pipeline_returns_figures(capsys: pytest.CaptureFixture[str]) -> None:
    result = module.main(["20"])
    assert set(result["estimator_us"]) == set(module.ESTIMATOR_MODES)
    assert set(result["controller_us"]) == {m.value for m in module.CONTROLLER_MODES}
    assert all(us > 0 for us in (*result["estimator_us"].values(), *result["controller_us"].values()))
    assert result["lengths_from_scan_us"] > 0
    bellows = result["bellows_estimate"]
    assert bellows["reference_us"] > 0 and bellows["fast_us"] > 0
    assert bellows["speedup"] == bellows["reference_us"] / bellows["fast_us"]
    assert bellows["max_abs_difference"] < 1e-12  # the two paths agree (test_bellows_fast_path has the details)
    assert "JointEstimator.step revolute" in capsys.readouterr().out
