"""recover_bag: killed writers, truncated and bit-flipped files, originals kept."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from bag_testkit import (
    Written,
    assert_same_message,
    make_message,
    serialize,
    write_sample_bag,
)
from mcap.reader import make_reader

from softinduct_ros.bags.errors import BagConfigError, BagReadError
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.recover import recover_bag
from softinduct_ros.bags.writer import BagWriter

FLUSH_INTERVAL_S = 0.05

_CHILD = """
import sys, time
from pathlib import Path
from softinduct_ros.bags.writer import BagWriter
writer = BagWriter(Path(sys.argv[1]), flush_interval_s=float(sys.argv[2]))
writer.add_topic("/a", "std_msgs/msg/Bool")
writer.add_topic("/b", "std_msgs/msg/Bool")
index = 0
while True:
    data = b"\\x00\\x01\\x00\\x00" + bytes([index % 2])
    t_a = time.monotonic_ns()
    writer.write("/a", data, t_a)
    t_b = time.monotonic_ns()  # after /a's write, which may have flushed
    writer.write("/b", data, t_b)
    print(index, t_a, t_b, flush=True)
    index += 1
    time.sleep(0.0005)
"""


def _kill_writer_midway(bag_dir: Path, lines_before_kill: int) -> dict[str, list[int]]:
    """Run a writer process, SIGKILL it; return the log time of every write it reported, per topic."""
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(bag_dir), str(FLUSH_INTERVAL_S)],
        stdout=subprocess.PIPE,
        text=True,
    )
    with child:
        lines = [child.stdout.readline() for _ in range(lines_before_kill)]
        child.send_signal(signal.SIGKILL)
        child.wait()
        reported = [line.split() for line in lines + child.stdout.read().splitlines()]
    complete = [fields for fields in reported if len(fields) == 3]  # skip a torn last line
    assert [int(f[0]) for f in complete] == list(range(len(complete)))
    return {"/a": [int(f[1]) for f in complete], "/b": [int(f[2]) for f in complete]}


@pytest.fixture(scope="module")
def killed_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, list[int]]]:
    bag_dir = tmp_path_factory.mktemp("crash") / "killed"
    return bag_dir, _kill_writer_midway(bag_dir, lines_before_kill=400)


def test_killed_writer_leaves_an_unindexed_bag(
    killed_bag: tuple[Path, dict[str, list[int]]], tmp_path: Path
) -> None:
    copy = tmp_path / "killed"
    shutil.copytree(killed_bag[0], copy)  # the module's bag is recovered by other tests
    assert not (copy / "metadata.yaml").exists()
    with pytest.raises(BagReadError, match="bag recover"):
        BagReader(copy)


@pytest.fixture(scope="module")
def recovered(killed_bag: tuple[Path, dict[str, list[int]]]) -> tuple[Path, dict[str, list[int]], dict]:
    bag_dir, reported_ns = killed_bag
    report = recover_bag(bag_dir)
    with BagReader(bag_dir) as reader:
        per_topic: dict[str, list[tuple[int, bytes]]] = {"/a": [], "/b": []}
        for message in reader.messages():
            per_topic[message.topic].append((message.log_time_ns, message.data))
    return bag_dir, reported_ns, {"report": report, "messages": per_topic}


def test_recovery_loses_at_most_one_flush_interval_per_topic(recovered: tuple) -> None:
    _, reported_ns, result = recovered
    cutoff_ns = reported_ns["/b"][-1] - int(FLUSH_INTERVAL_S * 1e9)  # the last write reported
    for topic in ("/a", "/b"):
        written = reported_ns[topic]
        kept = len(result["messages"][topic])
        assert kept <= len(written) + 1  # at most the one write in progress at the kill
        if kept < len(written):  # the first lost write is younger than one flush interval
            assert written[kept] > cutoff_ns, topic


def test_recovered_messages_are_the_written_ones_in_order(recovered: tuple) -> None:
    _, reported_ns, result = recovered
    for topic in ("/a", "/b"):
        messages, written = result["messages"][topic], reported_ns[topic]
        assert [t for t, _ in messages][: len(written)] == written[: len(messages)]
    messages = result["messages"]["/a"]
    assert [data[-1] for _, data in messages] == [i % 2 for i in range(len(messages))]


def test_recovery_writes_metadata_and_keeps_the_original(recovered: tuple) -> None:
    bag_dir, _, result = recovered
    info = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == sum(result["report"].topic_counts.values())
    assert (bag_dir / "killed_0.mcap.orig").is_file()
    assert result["report"].files[0].original == bag_dir / "killed_0.mcap.orig"


def _unindexed_copy(
    tmp_path: Path, count: int = 30, **options: object
) -> tuple[Path, list[Written]]:
    """Write ``count`` messages flushing after every 10 and copy the file before close.

    Returns the copy's bag folder (what a SIGKILL would leave) and the messages; the closed
    original stays at ``tmp_path/live`` (same bytes up to the copy's end, plus its index).
    """
    live, snapshot = tmp_path / "live", tmp_path / "snap"
    written = []
    snapshot.mkdir()
    with BagWriter(live, flush_interval_s=3600.0, **options) as writer:
        writer.add_topic("/h", "std_msgs/msg/Header")
        for index in range(count):
            message = make_message("std_msgs/msg/Header", index)
            writer.write("/h", serialize(message, "std_msgs/msg/Header"), 1000 + index)
            written.append(Written("/h", "std_msgs/msg/Header", 1000 + index, message))
            if index % 10 == 9:
                writer.flush()
        shutil.copy(live / "live_0.mcap", snapshot / "snap_0.mcap")
    return snapshot, written


def _chunk_spans(closed_file: Path) -> list[tuple[int, int]]:
    """Return (offset, length) of every chunk record, from the mcap library's summary."""
    with closed_file.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    return [(c.chunk_start_offset, c.chunk_length) for c in summary.chunk_indexes]


def _flip_byte_in_chunk(path: Path, chunk: tuple[int, int]) -> None:
    data = bytearray(path.read_bytes())
    data[chunk[0] + chunk[1] // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def test_recovered_message_content_is_unchanged(tmp_path: Path) -> None:
    bag_dir, written = _unindexed_copy(tmp_path)
    recover_bag(bag_dir)
    with BagReader(bag_dir) as reader:
        got = list(reader.decoded())
    assert [m.log_time_ns for m, _ in got] == [w.log_time_ns for w in written]
    for (_, message), want in zip(got, written, strict=True):
        assert_same_message(message, want.message)


def test_original_is_kept_byte_for_byte(tmp_path: Path) -> None:
    bag_dir, _ = _unindexed_copy(tmp_path)
    before = (bag_dir / "snap_0.mcap").read_bytes()
    recover_bag(bag_dir)
    assert (bag_dir / "snap_0.mcap.orig").read_bytes() == before


@pytest.mark.parametrize("keep_fraction", [0.2, 0.5, 0.77, 0.99])
def test_truncated_file_recovers_a_clean_prefix(tmp_path: Path, keep_fraction: float) -> None:
    bag_dir, written = _unindexed_copy(tmp_path)
    path = bag_dir / "snap_0.mcap"
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep_fraction)])
    report = recover_bag(bag_dir)
    with BagReader(bag_dir) as reader:
        times = [m.log_time_ns for m in reader.messages()]
    assert times == [w.log_time_ns for w in written][: len(times)]
    assert report.files[0].truncated
    assert report.bytes_dropped > 0


def test_truncated_uncompressed_chunk_is_salvaged(tmp_path: Path) -> None:
    bag_dir, _ = _unindexed_copy(tmp_path, compression=False)
    start, length = _chunk_spans(tmp_path / "live" / "live_0.mcap")[2]
    path = bag_dir / "snap_0.mcap"
    path.write_bytes(path.read_bytes()[: start + length // 2])  # cut inside the third chunk
    report = recover_bag(bag_dir)
    salvaged = report.files[0].salvaged_messages
    assert 0 < salvaged < 10
    assert report.topic_counts == {"/h": 20 + salvaged}


def test_bit_flipped_chunk_is_dropped_and_the_rest_kept(tmp_path: Path) -> None:
    bag_dir, _ = _unindexed_copy(tmp_path)
    _flip_byte_in_chunk(bag_dir / "snap_0.mcap", _chunk_spans(tmp_path / "live" / "live_0.mcap")[1])
    report = recover_bag(bag_dir)
    assert report.files[0].chunks_dropped == 1
    assert report.topic_counts == {"/h": 20}


def test_bit_flip_in_an_indexed_bag_is_detected_and_repaired(tmp_path: Path) -> None:
    _unindexed_copy(tmp_path)
    path = tmp_path / "live" / "live_0.mcap"
    _flip_byte_in_chunk(path, _chunk_spans(path)[1])
    with BagReader(tmp_path / "live") as reader, pytest.raises(BagReadError, match="live_0.mcap"):
        list(reader.messages())
    report = recover_bag(tmp_path / "live")
    assert report.files[0].chunks_dropped == 1
    assert report.topic_counts == {"/h": 20}


def test_recovering_an_intact_bag_changes_no_file(tmp_path: Path) -> None:
    bag_dir = tmp_path / "sample"
    written = write_sample_bag(bag_dir, count=10)
    before = (bag_dir / "sample_0.mcap").read_bytes()
    report = recover_bag(bag_dir)
    assert report.files[0].original is None
    assert (bag_dir / "sample_0.mcap").read_bytes() == before
    assert sum(report.topic_counts.values()) == len(written)


def test_split_bag_with_killed_last_file_lists_all_files(tmp_path: Path) -> None:
    live, bag_dir = tmp_path / "live", tmp_path / "snap"
    bag_dir.mkdir()
    with BagWriter(live) as writer:
        writer.add_topic("/h", "std_msgs/msg/Header")
        writer.write(
            "/h", serialize(make_message("std_msgs/msg/Header", 0), "std_msgs/msg/Header"), 1
        )
        writer.split()
        writer.write(
            "/h", serialize(make_message("std_msgs/msg/Header", 1), "std_msgs/msg/Header"), 2
        )
        writer.flush()
        shutil.copy(live / "live_0.mcap", bag_dir / "snap_0.mcap")
        shutil.copy(live / "live_1.mcap", bag_dir / "snap_1.mcap")
    report = recover_bag(bag_dir)
    info = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == ["snap_0.mcap", "snap_1.mcap"]
    assert [f.original is None for f in report.files] == [True, False]
    assert info["message_count"] == 2


def test_non_mcap_file_is_a_read_error(tmp_path: Path) -> None:
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "b_0.mcap").write_bytes(b"this is not an mcap file at all")
    with pytest.raises(BagReadError, match="not an MCAP file"):
        recover_bag(tmp_path / "b")


def test_folder_without_mcap_is_a_read_error(tmp_path: Path) -> None:
    with pytest.raises(BagReadError, match="no .mcap"):
        recover_bag(tmp_path)


def test_leftover_orig_file_blocks_recovery(tmp_path: Path) -> None:
    bag_dir, _ = _unindexed_copy(tmp_path)
    (bag_dir / "snap_0.mcap.orig").write_bytes(b"earlier")
    with pytest.raises(BagConfigError, match="earlier recovery"):
        recover_bag(bag_dir)
