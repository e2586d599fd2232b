"""tools/reliability_report.py renders the figures the tests recorded (no suite run here)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
from reliability_figures import FIGURES_ENV, record_figure
from ros_testing import REPO


def _tool():
    spec = importlib.util.spec_from_file_location("reliability_report", REPO / "tools" / "reliability_report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_recorded_figures_become_one_table_per_group(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    figures_path = tmp_path / "figures.jsonl"
    monkeypatch.setenv(FIGURES_ENV, str(figures_path))
    record_figure("kill -9 controller", "vented", "504.4 ms", "node death")
    record_figure("a | b", "flagged", "0 lost", "sensor")
    figures = [json.loads(line) for line in figures_path.read_text().splitlines()]
    page = _tool().render(figures, "1 passed in 2.0s", "now, 2 cores")
    assert page.index("## Node death") < page.index("## Sensor")
    assert "| kill -9 controller | vented | 504.4 ms |" in page
    assert "| a \\| b | flagged | 0 lost |" in page and "`1 passed in 2.0s`" in page


def test_without_the_variable_nothing_is_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(FIGURES_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    record_figure("x", "y", "z")
    assert not list(tmp_path.iterdir())
