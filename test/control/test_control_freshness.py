"""Tests of softinduct_ros.control.freshness: properties with hypothesis, then each verdict."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.freshness import FreshnessConfig, StampGate, StampVerdict, judge_stamp

NOW_NS = 1_700_000_000 * 10**9
CONFIG = FreshnessConfig(max_age_s=0.5, max_future_s=0.05)
STAMPS = st.integers(min_value=-(2**63), max_value=2**63 - 1)
LIMITS = st.floats(min_value=0.0, max_value=1e6, allow_nan=False)


@given(STAMPS, st.integers(min_value=1, max_value=2**63 - 1), LIMITS, LIMITS)
def test_a_fresh_verdict_means_the_stamp_is_within_both_limits(stamp_ns: int, now_ns: int, age: float,
                                                                future: float) -> None:
    config = FreshnessConfig(age, future)
    if judge_stamp(stamp_ns, now_ns, config) is StampVerdict.FRESH:
        age_s = (now_ns - stamp_ns) / 1e9
        assert age == 0.0 or (stamp_ns > 0 and age_s <= age)
        assert future == 0.0 or -age_s <= future


@given(STAMPS, STAMPS)
def test_both_limits_zero_accept_every_stamp(stamp_ns: int, now_ns: int) -> None:
    assert judge_stamp(stamp_ns, now_ns, FreshnessConfig(0.0, 0.0)) is StampVerdict.FRESH


@pytest.mark.parametrize(("verdict", "stamp_ns", "now_ns"), [
    (StampVerdict.FRESH, NOW_NS - 400_000_000, NOW_NS),
    (StampVerdict.FRESH, NOW_NS + 40_000_000, NOW_NS),
    (StampVerdict.STALE, NOW_NS - 600_000_000, NOW_NS),
    (StampVerdict.FUTURE, NOW_NS + 60_000_000, NOW_NS),
    (StampVerdict.UNSTAMPED, 0, NOW_NS),
    (StampVerdict.NO_CLOCK, NOW_NS, 0),
])
def test_each_verdict(verdict: StampVerdict, stamp_ns: int, now_ns: int) -> None:
    assert judge_stamp(stamp_ns, now_ns, CONFIG) is verdict


def test_zero_age_limit_keeps_the_future_check_only() -> None:
    config = FreshnessConfig(max_age_s=0.0, max_future_s=0.05)
    assert judge_stamp(1, NOW_NS, config) is StampVerdict.FRESH
    assert judge_stamp(NOW_NS + 10**9, NOW_NS, config) is StampVerdict.FUTURE


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_invalid_limit_is_refused_with_its_name(bad: float) -> None:
    with pytest.raises(ControlConfigError, match="max_future_s"):
        FreshnessConfig(max_age_s=0.5, max_future_s=bad)


def test_gate_counts_rejections_per_reason_and_restarts_after_a_report() -> None:
    gate = StampGate(CONFIG)
    verdicts = [gate.admit(stamp, NOW_NS) for stamp in (NOW_NS, NOW_NS - 2 * 10**9, NOW_NS - 10**9, 0, NOW_NS + 10**9)]
    counts, worst_s = gate.take_counts()
    assert verdicts[0] is StampVerdict.FRESH
    assert counts == {"stale": 2, "future": 1, "unstamped": 1, "no_clock": 0}
    assert worst_s == pytest.approx(NOW_NS / 1e9)  # the zero stamp is the farthest from now
    assert gate.take_counts() == ({"stale": 0, "future": 0, "unstamped": 0, "no_clock": 0}, 0.0)


def test_gate_uses_new_limits_after_configure() -> None:
    gate = StampGate(CONFIG)
    gate.configure(FreshnessConfig(max_age_s=5.0, max_future_s=0.05))
    assert gate.admit(NOW_NS - 2 * 10**9, NOW_NS) is StampVerdict.FRESH
