"""BagReader and read_topic_arrays: order, filters, arrays, interop, clean errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_testkit import (
    TOPICS,
    Written,
    assert_same_message,
    make_message,
    serialize,
    write_sample_bag,
)
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter

from softinduct_ros.bags.errors import BagConfigError, BagReadError
from softinduct_ros.bags.reader import BagReader, read_topic_arrays
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter


def test_messages_come_in_log_time_order_with_types(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    with BagReader(bag_dir) as reader:
        got = [(m.topic, m.msgtype, m.log_time_ns) for m in reader.messages()]
    assert got == [
        (w.topic, w.msgtype, w.log_time_ns) for w in sorted(written, key=lambda w: w.log_time_ns)
    ]


def test_messages_are_merged_in_time_order_across_split_files(tmp_path: Path) -> None:
    written = write_sample_bag(tmp_path / "split", count=60, max_bag_size_bytes=4096)
    with BagReader(tmp_path / "split") as reader:
        assert len(reader.files) > 1
        times = [m.log_time_ns for m in reader.messages()]
    assert times == sorted(w.log_time_ns for w in written)


def test_topic_filter_and_time_range(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    start, end = written[40].log_time_ns, written[80].log_time_ns
    with BagReader(bag_dir) as reader:
        got = [m.log_time_ns for m in reader.messages(["/estop"], start_ns=start, end_ns=end)]
    assert got == [
        w.log_time_ns for w in written if w.topic == "/estop" and start <= w.log_time_ns < end
    ]


def test_unknown_topic_filter_is_rejected(sample_bag: tuple[Path, list[Written]]) -> None:
    with BagReader(sample_bag[0]) as reader, pytest.raises(BagConfigError, match="/nope"):
        reader.messages(["/nope"])


def test_topics_summary_matches_written(sample_bag: tuple[Path, list[Written]]) -> None:
    with BagReader(sample_bag[0]) as reader:
        topics = reader.topics
    assert {name: (t.msgtype, t.message_count) for name, t in topics.items()} == {
        name: (msgtype, 40) for name, msgtype in TOPICS.items()
    }
    assert yaml.safe_load(topics["/estop"].offered_qos_profiles)[0]["depth"] == 10


def test_deserialize_round_trips_messages(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    with BagReader(bag_dir) as reader:
        decoded = [obj for _, obj in reader.decoded(["/inductance"])]
    for obj, want in zip(decoded, [w for w in written if w.topic == "/inductance"], strict=True):
        assert_same_message(obj, want.message)


def test_bare_mcap_file_is_readable(sample_bag: tuple[Path, list[Written]]) -> None:
    with BagReader(sample_bag[0] / "sample_0.mcap") as reader:
        assert reader.message_count == len(sample_bag[1])


def test_read_topic_arrays_returns_fields_and_stamps(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    bag_dir, written = sample_bag
    arrays = read_topic_arrays(
        bag_dir, "/inductance", ["inductance_h", "sequence", "header.frame_id"]
    )
    scans = [w for w in written if w.topic == "/inductance"]
    assert arrays.values["inductance_h"].shape == (40, 3)
    np.testing.assert_array_equal(
        arrays.values["inductance_h"], np.stack([w.message.inductance_h for w in scans])
    )
    np.testing.assert_array_equal(arrays.values["sequence"], np.arange(40))
    assert list(arrays.values["header.frame_id"][:3]) == ["frame0", "frame1", "frame2"]
    np.testing.assert_array_equal(arrays.log_time_ns, [w.log_time_ns for w in scans])
    stamps = [w.message.header.stamp.sec * 10**9 + w.message.header.stamp.nanosec for w in scans]
    np.testing.assert_array_equal(arrays.stamp_ns, stamps)


def test_read_topic_arrays_without_header_has_no_stamps(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    arrays = read_topic_arrays(sample_bag[0], "/estop", ["data"])
    assert arrays.stamp_ns is None
    np.testing.assert_array_equal(arrays.values["data"], [bool(i % 2) for i in range(40)])


def test_read_topic_arrays_unknown_field_names_the_field(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    with pytest.raises(BagConfigError, match="inductance_nh"):
        read_topic_arrays(sample_bag[0], "/inductance", ["inductance_nh"])


def test_read_topic_arrays_ragged_field_is_an_error(tmp_path: Path) -> None:
    store = default_typestore()
    msgtype = "softinduct_msgs/msg/PressureArray"
    with BagWriter(tmp_path / "b") as writer:
        writer.add_topic("/p", msgtype)
        for count in (2, 3):
            message = make_message(msgtype, 0)
            message.pressure_pa = np.zeros(count)
            writer.write("/p", bytes(store.serialize_cdr(message, msgtype)), count)
    with pytest.raises(BagReadError, match="varying lengths"):
        read_topic_arrays(tmp_path / "b", "/p", ["pressure_pa"])


def test_bag_written_by_rosbags_is_readable(tmp_path: Path) -> None:
    store = default_typestore()
    msgtype = "softinduct_msgs/msg/InductanceArray"
    with RosbagsWriter(tmp_path / "rb", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/inductance", msgtype, typestore=store)
        for index in range(5):
            writer.write(connection, 100 + index, serialize(make_message(msgtype, index), msgtype))
    arrays = read_topic_arrays(tmp_path / "rb", "/inductance", ["sequence"])
    np.testing.assert_array_equal(arrays.values["sequence"], np.arange(5))


@pytest.mark.parametrize(
    ("setup", "match"),
    [
        ("missing", "does not exist"),
        ("empty_dir", "no .mcap"),
        ("text_file", "not an MCAP file"),
        ("truncated", "bag recover"),
        ("missing_listed_file", "missing"),
        ("bad_metadata", "metadata"),
    ],
)
def test_bad_inputs_raise_one_line_read_errors(
    sample_bag: tuple[Path, list[Written]], tmp_path: Path, setup: str, match: str
) -> None:
    bag_dir = sample_bag[0]
    target = {
        "missing": tmp_path / "nope",
        "empty_dir": tmp_path / "empty",
        "text_file": tmp_path / "x.mcap",
    }
    target.setdefault(setup, bag_dir)
    if setup == "empty_dir":
        target[setup].mkdir()
    elif setup == "text_file":
        target[setup].write_text("hello, not a bag\n" * 10)
    elif setup == "truncated":
        data = (bag_dir / "sample_0.mcap").read_bytes()
        (bag_dir / "sample_0.mcap").write_bytes(data[: len(data) // 2])
    elif setup == "missing_listed_file":
        (bag_dir / "sample_0.mcap").unlink()
    elif setup == "bad_metadata":
        (bag_dir / "metadata.yaml").write_text("{unclosed: [")
    with pytest.raises(BagReadError, match=match) as caught:
        BagReader(target[setup])
    assert "\n" not in str(caught.value)
