"""``softinduct simulate``: summary output and a recorded bag of the graph's topics."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from softinduct_ros.bags import BagReader
from softinduct_ros.cli.main import main
from softinduct_ros.sim.recording import RECORDED_TOPICS


def test_simulate_prints_a_json_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "continuum", "--protocol", "verification", "--duration", "0.2", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["bed"] == "continuum" and summary["steps"] == 200
    assert set(summary["final_truth"]) == {"alpha", "alpha_camera"}


def test_simulate_records_every_topic_with_simulated_stamps(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "run"
    assert main(["simulate", "revolute", "--duration", "0.1", "--record", str(bag), "--json"]) == 0
    capsys.readouterr()
    with BagReader(bag) as reader:
        assert set(reader.topics) == set(RECORDED_TOPICS)
        inductance = list(reader.messages(topics=["/inductance"]))
        scan = reader.deserialize(inductance[-1])
        pressures = reader.deserialize(next(iter(reader.messages(topics=["/pressures"]))))
    assert len(inductance) == pytest.approx(100, abs=2)
    assert list(scan.channel_names) == list(pressures.names) == ["muscle_1", "muscle_2"]
    assert scan.header.stamp.sec * 10**9 + scan.header.stamp.nanosec == inductance[-1].log_time_ns <= 100_000_000
    assert 2.0e-6 < min(scan.inductance_h) and max(scan.inductance_h) < 8.0e-6


def test_simulate_rejects_a_negative_duration(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "revolute", "--duration", "-1"]) == 1
    assert "--duration" in capsys.readouterr().err
