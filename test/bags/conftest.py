"""Fixtures of the bag tests (helpers live in bag_testkit)."""

from __future__ import annotations

from pathlib import Path

import pytest
from bag_testkit import Written, write_sample_bag


@pytest.fixture
def sample_bag(tmp_path: Path) -> tuple[Path, list[Written]]:
    """A closed 4-topic bag of 40 messages per topic and what was written."""
    bag_dir = tmp_path / "sample"
    return bag_dir, write_sample_bag(bag_dir)
