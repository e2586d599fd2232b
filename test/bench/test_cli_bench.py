"""``softinduct bench`` on a tiny configuration: the runner works and returns every required key."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from softinduct_ros.bench.suite import REQUIRED_KEYS
from softinduct_ros.cli.main import main


@pytest.mark.ros
@pytest.mark.slow
def test_tiny_bench_prints_json_with_the_required_keys(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    output = tmp_path / "result.json"
    status = main(["bench", "--quick", "--json", "--sections", "graph,recorder", "--graph", "composed_events",
                   "--duration-s", "0.5", "--output", str(output), "--workdir", str(tmp_path / "runs")])
    printed = json.loads(capsys.readouterr().out)
    assert status == 0
    assert set(REQUIRED_KEYS) <= set(printed)
    assert printed["deployment"] == "composed_events"
    assert json.loads(output.read_text())["figures"] == printed["figures"]
    # the host's speed at the start, the end and before each graph run, against the start
    speed = {item["name"]: item for item in printed["figures"] if "host" in item["name"]}
    assert set(speed) == {"composed_events host Python workload", "composed_events host wake-up CPU"}
    workload = speed["composed_events host Python workload"]
    assert workload["baseline"] == printed["machine"]["host_speed"]["python_us_per_1000"] > 0.0
    assert workload["ratio"] == workload["value"] / workload["baseline"]
    assert printed["host_speed_end"]["wakeup_cpu_us"] >= 0.0


def test_an_unknown_section_is_a_user_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--sections", "graph,gpu"]) == 1
    assert "ERROR: --sections 'graph,gpu': unknown ['gpu']" in capsys.readouterr().err
