"""BagWriter: rosbag2 MCAP bags readable by independent readers, splitting, errors."""

from __future__ import annotations

import errno
import shutil
import threading
from pathlib import Path

import pytest
import yaml
from bag_testkit import (
    QOS_RELIABLE,
    TOPICS,
    Written,
    assert_same_message,
    make_message,
    serialize,
    write_sample_bag,
)
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader

from softinduct_ros.bags import filesink
from softinduct_ros.bags.errors import BagConfigError, BagWriteError
from softinduct_ros.bags.recover import recover_bag
from softinduct_ros.bags.writer import BagWriter


def _metadata(bag_dir: Path) -> dict:
    return yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def _expected_order(written: list[Written]) -> list[Written]:
    return sorted(written, key=lambda w: w.log_time_ns)


def test_bag_folder_layout_follows_rosbag2(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, _ = sample_bag
    assert sorted(p.name for p in bag_dir.iterdir()) == ["metadata.yaml", "sample_0.mcap"]


def test_mcap_library_decodes_every_message_from_embedded_schemas(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    bag_dir, written = sample_bag
    with (bag_dir / "sample_0.mcap").open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        decoded = list(reader.iter_decoded_messages(log_time_order=True))
    expected = _expected_order(written)
    assert [(c.topic, m.log_time) for _, c, m, _ in decoded] == [
        (w.topic, w.log_time_ns) for w in expected
    ]
    for (schema, _, _, message), want in zip(decoded, expected, strict=True):
        assert schema.name == want.msgtype
        assert_same_message(message, want.message)


def test_rosbags_anyreader_reads_every_message(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    with AnyReader([bag_dir]) as reader:
        got = [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]
    expected = _expected_order(written)
    assert [(topic, t) for topic, t, _ in got] == [(w.topic, w.log_time_ns) for w in expected]
    for (_, _, message), want in zip(got, expected, strict=True):
        assert_same_message(message, want.message)


def test_rosbags_rosbag2_reader_parses_metadata_and_qos(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    bag_dir, written = sample_bag
    with Rosbag2Reader(bag_dir) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        estop = next(c for c in reader.connections if c.topic == "/estop")
    assert counts == {topic: sum(w.topic == topic for w in written) for topic in TOPICS}
    assert estop.ext.offered_qos_profiles[0].depth == 10
    assert estop.ext.offered_qos_profiles[0].reliability.name == "RELIABLE"


def test_metadata_yaml_matches_what_was_written(sample_bag: tuple[Path, list[Written]]) -> None:
    bag_dir, written = sample_bag
    info = _metadata(bag_dir)
    times = [w.log_time_ns for w in written]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["message_count"] == len(written)
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(times)
    assert info["duration"]["nanoseconds"] == max(times) - min(times)
    assert info["relative_file_paths"] == ["sample_0.mcap"]
    assert info["files"][0]["message_count"] == len(written)
    assert {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    } == {topic: 40 for topic in TOPICS}


def test_metadata_records_hashes_qos_and_chunk_compression(
    sample_bag: tuple[Path, list[Written]],
) -> None:
    info = _metadata(sample_bag[0])
    topics = {
        t["topic_metadata"]["name"]: t["topic_metadata"] for t in info["topics_with_message_count"]
    }
    assert topics["/estop"]["offered_qos_profiles"] == yaml.safe_load(QOS_RELIABLE)
    assert topics["/header"]["offered_qos_profiles"] == []
    assert all(t["type_description_hash"].startswith("RIHS01_") for t in topics.values())
    assert info["custom_data"]["softinduct.chunk_compression"] == "zstd"


def test_uncompressed_bag_has_uncompressed_chunks(tmp_path: Path) -> None:
    write_sample_bag(tmp_path / "raw", count=5, compression=False)
    with (tmp_path / "raw" / "raw_0.mcap").open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert {c.compression for c in summary.chunk_indexes} == {""}


def _split_files(bag_dir: Path) -> list[str]:
    return _metadata(bag_dir)["relative_file_paths"]


def test_split_by_size_writes_several_listed_files(tmp_path: Path) -> None:
    written = write_sample_bag(
        tmp_path / "big", count=200, max_bag_size_bytes=8192, compression=False
    )
    files = _split_files(tmp_path / "big")
    assert len(files) > 2
    assert files == [f"big_{i}.mcap" for i in range(len(files))]
    assert sum(f["message_count"] for f in _metadata(tmp_path / "big")["files"]) == len(written)


def test_split_by_duration_bounds_each_file_span(tmp_path: Path) -> None:
    write_sample_bag(tmp_path / "long", count=100, max_bag_duration_s=0.25)
    files = _metadata(tmp_path / "long")["files"]
    assert len(files) == 4  # 100 scans at 100 Hz = 0.99 s of log time
    assert all(f["duration"]["nanoseconds"] < 250_000_000 for f in files)


def test_explicit_split_starts_next_file_with_all_topics(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b") as writer:
        writer.add_topic("/h", "std_msgs/Header")
        writer.write(
            "/h", serialize(make_message("std_msgs/msg/Header", 0), "std_msgs/msg/Header"), 1
        )
        new_file = writer.split()
        writer.write(
            "/h", serialize(make_message("std_msgs/msg/Header", 1), "std_msgs/msg/Header"), 2
        )
    assert new_file.name == "b_1.mcap"
    assert [f["message_count"] for f in _metadata(tmp_path / "b")["files"]] == [1, 1]


def test_unregistered_topic_is_rejected(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b") as writer, pytest.raises(BagConfigError, match="add_topic"):
        writer.write("/nope", b"\x00\x01\x00\x00", 1)


def test_topic_reregistered_with_other_type_is_rejected(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b") as writer:
        writer.add_topic("/x", "std_msgs/msg/Header")
        writer.add_topic("/x", "std_msgs/msg/Header")
        with pytest.raises(BagConfigError, match="already registered"):
            writer.add_topic("/x", "std_msgs/msg/Bool")


@pytest.mark.parametrize(
    ("name", "msgtype", "qos", "match"),
    [
        ("x", "std_msgs/msg/Header", "", "fully qualified"),
        ("/x", "std_msgs/msg/Nope", "", "unknown message type"),
        ("/x", "std_msgs/msg/Header", "depth: [", "YAML list"),
        ("/x", "std_msgs/msg/Header", "depth: 3", "YAML list"),
    ],
)
def test_bad_topic_registration_is_rejected(
    tmp_path: Path, name: str, msgtype: str, qos: str, match: str
) -> None:
    with BagWriter(tmp_path / "b") as writer, pytest.raises(BagConfigError, match=match):
        writer.add_topic(name, msgtype, qos)


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("flush_interval_s", 0.0),
        ("flush_interval_s", float("nan")),
        ("max_bag_size_bytes", 10),
        ("max_bag_duration_s", -1.0),
    ],
)
def test_bad_writer_option_is_rejected(tmp_path: Path, option: str, value: float) -> None:
    with pytest.raises(BagConfigError, match=option):
        BagWriter(tmp_path / "b", **{option: value})


def test_non_empty_bag_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "other.txt").write_text("x")
    with pytest.raises(BagConfigError, match="not empty"):
        BagWriter(tmp_path / "b")


def test_unwritable_location_raises_bag_write_error_with_errno(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(BagWriteError, match="file") as caught:
        BagWriter(tmp_path / "file" / "bag")
    assert caught.value.errno == errno.ENOTDIR
    assert isinstance(caught.value, OSError)


def _fail_writes(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_space(fd: int, data: bytes) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(filesink.os, "write", no_space)


def _header_bytes(index: int) -> bytes:
    return serialize(make_message("std_msgs/msg/Header", index), "std_msgs/msg/Header")


@pytest.mark.parametrize("left_to_thread", [False, True], ids=["flush", "flush_without_wait_then_flush"])
def test_disk_full_raises_bag_write_error_naming_file_and_errno(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, left_to_thread: bool
) -> None:
    writer = BagWriter(tmp_path / "b")
    writer.add_topic("/h", "std_msgs/msg/Header")
    writer.write("/h", _header_bytes(0), 1)
    _fail_writes(monkeypatch)
    with pytest.raises(BagWriteError, match="b_0.mcap") as caught:
        if left_to_thread:  # the writer thread fails; this call or the next raises its error
            writer.flush(wait=False)
        writer.flush()
    assert caught.value.errno == errno.ENOSPC
    with pytest.raises(BagWriteError, match="stopped after a write error"):
        writer.write("/h", _header_bytes(1), 2)
    writer.close()


def test_data_flushed_before_a_write_error_is_recoverable(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    writer = BagWriter(tmp_path / "b")
    writer.add_topic("/h", "std_msgs/msg/Header")
    for index in range(10):
        writer.write("/h", _header_bytes(index), index + 1)
    writer.flush()
    writer.write("/h", _header_bytes(10), 11)
    _fail_writes(monkeypatch)
    with pytest.raises(BagWriteError):
        writer.flush()
    writer.close()
    monkeypatch.undo()
    assert recover_bag(tmp_path / "b").topic_counts == {"/h": 10}


def test_flush_puts_everything_written_on_disk(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / "live", flush_interval_s=3600.0)
    writer.add_topic("/h", "std_msgs/msg/Header")
    for index in range(25):
        writer.write("/h", _header_bytes(index), index + 1)
    writer.flush()
    snapshot = tmp_path / "snapshot"  # what a SIGKILL right now would leave
    snapshot.mkdir()
    shutil.copy(tmp_path / "live" / "live_0.mcap", snapshot / "snapshot_0.mcap")
    writer.close()
    assert recover_bag(snapshot).topic_counts == {"/h": 25}


def test_flush_without_wait_leaves_the_disk_to_the_writer_thread(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    disk = threading.Event()
    real_fsync = filesink.os.fsync

    def slow_fsync(fd: int) -> None:
        assert disk.wait(timeout=30.0), "the test never released the disk"
        real_fsync(fd)

    writer = BagWriter(tmp_path / "live", flush_interval_s=3600.0)
    writer.add_topic("/h", "std_msgs/msg/Header")
    for index in range(25):
        writer.write("/h", _header_bytes(index), index + 1)
    monkeypatch.setattr(filesink.os, "fsync", slow_fsync)
    writer.flush(wait=False)  # returns although the fsync cannot finish yet
    writer.write("/h", _header_bytes(25), 26)
    disk.set()
    writer.flush()
    snapshot = tmp_path / "snapshot"
    snapshot.mkdir()
    shutil.copy(tmp_path / "live" / "live_0.mcap", snapshot / "snapshot_0.mcap")
    writer.close()
    assert recover_bag(snapshot).topic_counts == {"/h": 26}


def test_context_manager_closes_bag_when_body_raises(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), BagWriter(tmp_path / "b") as writer:
        writer.add_topic("/h", "std_msgs/msg/Header")
        writer.write("/h", _header_bytes(0), 5)
        raise RuntimeError("boom")
    assert writer.closed
    assert _metadata(tmp_path / "b")["message_count"] == 1


def test_negative_log_time_is_rejected(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b") as writer:
        writer.add_topic("/h", "std_msgs/msg/Header")
        with pytest.raises(BagConfigError, match=">= 0"):
            writer.write("/h", _header_bytes(0), -1)
