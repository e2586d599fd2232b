"""benchmarks/bench_sim.py runs on a tiny configuration and returns its figures."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_sim.py"


def test_bench_sim_quick_returns_every_figure(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("bench_sim", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    figures = module.main(["--quick"])
    assert set(figures["real_time_factor"]) == {"revolute", "continuum", "bellows"}
    assert all(value > 0.0 for value in figures["real_time_factor"].values())
    assert 0.0 < figures["braid"]["ch4_stroke_r_squared"] <= 1.0
    assert "RTF revolute" in capsys.readouterr().out
