"""softinduct_ros.bench.sim runs on a tiny configuration and returns its figures."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import sim as module


def test_bench_sim_quick_returns_every_figure(capsys: pytest.CaptureFixture[str]) -> None:
    figures = module.main(["--quick"])
    assert set(figures["real_time_factor"]) == {"revolute", "continuum", "bellows"}
    assert all(value > 0.0 for value in figures["real_time_factor"].values())
    assert 0.0 < figures["braid"]["ch4_stroke_r_squared"] <= 1.0
    assert "RTF revolute" in capsys.readouterr().out
