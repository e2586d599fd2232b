"""benchmarks/bench_bag_writer.py runs on a tiny configuration and returns its figures."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_bag_writer.py"


def test_bench_bag_writer_returns_figures(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("bench_bag_writer", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    results = module.main(n_messages=400)
    for label in ("zstd", "none"):
        assert results[label]["softinduct"]["msg_per_s"] > 0
        assert results[label]["rosbags"]["bag_bytes"] > 0
        assert results[label]["ratio"] > 0
    assert "ratio" in capsys.readouterr().out
