"""RetryingDevice: failures are counted and reported, the device re-opened after retry_s."""

from __future__ import annotations

import pytest

from softinduct_ros.hardware.errors import HardwareError
from softinduct_ros.hardware.link import RetryingDevice


class Flaky:
    def __init__(self, fail: list[bool]) -> None:
        self.fail = fail
        self.closed = False

    def act(self) -> str:
        if self.fail.pop(0):
            raise HardwareError("nack", 121)
        return "ok"

    def close(self) -> None:
        self.closed = True


def test_failed_action_closes_reports_and_reopens_after_retry() -> None:
    opened: list[Flaky] = []
    reports: list[str] = []
    plan = [True, False]

    def opener() -> Flaky:
        opened.append(Flaky(plan))
        return opened[-1]

    link = RetryingDevice(opener, retry_s=1.0, report=reports.append)
    assert link.use(0.0, Flaky.act) is None
    assert opened[0].closed and link.failures == 1 and "nack" in reports[0]
    assert link.use(0.5, Flaky.act) is None and len(opened) == 1  # still waiting
    assert link.use(1.0, Flaky.act) == "ok" and len(opened) == 2 and link.healthy


def test_open_failure_is_counted_not_raised() -> None:
    def opener() -> Flaky:
        raise HardwareError("cannot open /dev/i2c-1", 2)

    link = RetryingDevice(opener, retry_s=0.1, report=lambda m: None)
    assert link.use(0.0, Flaky.act) is None
    assert link.failures == 1 and link.last_error.endswith("cannot open /dev/i2c-1")
    assert not link.healthy


def test_other_errors_propagate() -> None:
    link = RetryingDevice(lambda: Flaky([]), retry_s=0.1, report=lambda m: None)
    with pytest.raises(IndexError):
        link.use(0.0, Flaky.act)
