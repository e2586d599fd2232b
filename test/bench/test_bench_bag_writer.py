"""softinduct_ros.bench.bag_writer runs on a tiny configuration and returns its figures."""

from __future__ import annotations

import pytest

from softinduct_ros.bench import bag_writer as module


def test_bench_bag_writer_returns_figures(capsys: pytest.CaptureFixture[str]) -> None:
    results = module.main(n_messages=400)
    for label in ("zstd", "none"):
        assert results[label]["softinduct"]["msg_per_s"] > 0
        assert results[label]["rosbags"]["bag_bytes"] > 0
        assert results[label]["ratio"] > 0
    assert "ratio" in capsys.readouterr().out
