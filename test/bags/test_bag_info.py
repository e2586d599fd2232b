"""bag_info: numbers like ``ros2 bag info``."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import pytest
from bag_testkit import TOPICS, Written, write_sample_bag

from softinduct_ros.bags.info import bag_info, format_bag_info, iso_time


def test_info_counts_and_time_span(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    info = bag_info(bag_dir)
    times = [w.log_time_ns for w in written]
    assert info["message_count"] == len(written)
    assert (info["start_ns"], info["end_ns"]) == (min(times), max(times))
    assert info["duration_s"] == pytest.approx((max(times) - min(times)) / 1e9)
    assert info["size_bytes"] == (bag_dir / "sample_0.mcap").stat().st_size
    assert info["ros_distro"] == "kilted"


def test_info_topics_with_types_counts_and_rates(sample_bag: tuple[Path, list[Written]]) -> None:
    topics = {t["name"]: t for t in bag_info(sample_bag[0])["topics"]}
    assert {name: t["type"] for name, t in topics.items()} == TOPICS
    assert all(t["count"] == 40 and t["serialization_format"] == "cdr" for t in topics.values())
    # 40 messages every 10 ms: 39 periods over a bag of 390 ms + 3 µs of topic offsets.
    assert topics["/header"]["rate_hz"] == pytest.approx(39 / 0.390003)


@pytest.mark.parametrize(("compression", "expected"), [(True, "zstd"), (False, "none")])
def test_info_reports_chunk_compression(tmp_path: Path, compression: bool, expected: str) -> None:
    write_sample_bag(tmp_path / "b", count=3, compression=compression)
    assert bag_info(tmp_path / "b")["compression"] == expected


def test_info_lists_every_split_file(tmp_path: Path) -> None:
    write_sample_bag(tmp_path / "b", count=100, max_bag_duration_s=0.5)
    info = bag_info(tmp_path / "b")
    assert [Path(f["path"]).name for f in info["files"]] == ["b_0.mcap", "b_1.mcap"]
    assert sum(f["message_count"] for f in info["files"]) == info["message_count"] == 400


def test_iso_time_keeps_nanoseconds() -> None:
    stamp = 1_700_000_000_123_456_789
    expected = datetime.fromtimestamp(1_700_000_000, tz=UTC).strftime("%Y-%m-%dT%H:%M:%S")
    assert iso_time(stamp) == f"{expected}.123456789+00:00"


def test_format_has_one_line_per_topic(sample_bag: tuple[Path, list[Written]]) -> None:
    text = format_bag_info(bag_info(sample_bag[0]))
    assert sum(line.strip().startswith("Topic: ") for line in text.splitlines()) == len(TOPICS)
    assert "Messages:          160" in text
