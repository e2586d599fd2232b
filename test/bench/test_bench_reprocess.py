"""softinduct_ros.bench.reprocess runs on a tiny configuration and returns its figures."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import reprocess as module


def test_bench_reprocess_returns_figures(capsys: pytest.CaptureFixture[str]) -> None:
    result = module.main(["0.2", "200"])
    assert result["scans"] == 40 and result["input_messages"] == 50
    assert result["scans_per_s"] > 0 and result["hour_at_1khz_s"] > 0
    assert "estimator core (BatchJointEstimator.run)" in result["stages_us_per_scan"]
    assert "one hour at 1 kHz" in capsys.readouterr().out
