"""In-process rclpy for node-layer unit tests (own random DDS domain per test module)."""

from __future__ import annotations

import random
from collections.abc import Iterator

import pytest
import rclpy
from rclpy.context import Context


@pytest.fixture
def ros_context() -> Iterator[Context]:
    """An initialised rclpy context in a random domain, shut down after the test."""
    context = Context()
    rclpy.init(context=context, domain_id=random.SystemRandom().randint(1, 101))
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)
