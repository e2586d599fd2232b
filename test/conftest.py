"""Shared fixtures: isolated ROS environments and child processes that are always cleaned up."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from ros_testing import ProcessGroup, ros_environment


@pytest.fixture
def ros_env() -> dict[str, str]:
    """Environment for child ROS processes in a random DDS domain, loopback only."""
    return ros_environment()


@pytest.fixture
def processes(tmp_path: Path, ros_env: dict[str, str]) -> Iterator[ProcessGroup]:
    """Start child processes in the test's ROS environment; all are stopped at teardown."""
    group = ProcessGroup(tmp_path, ros_env)
    try:
        yield group
    finally:
        group.close()
