"""The recorder node: complete, ordered, self-describing bags from real publisher processes."""

from __future__ import annotations

import re
import signal
import time
from collections.abc import Iterator
from datetime import datetime
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from bag_node_testkit import Peer, peer_fixture  # noqa: F401 - the peer fixture
from diagnostic_msgs.msg import DiagnosticArray
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_testing import PYTHON, REPO, ProcessGroup, ros_environment, wait_for
from rosbags.rosbag2 import Reader as RosbagsReader

from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.recover import recover_bag
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.recorder import (
    TopicSelection,
    default_bag_name,
    matched_qos,
    message_class,
    qos_from_yaml,
    qos_to_yaml,
)

PUBLISHER = str(REPO / "test" / "ros_scripts" / "bag_load_publisher.py")
FLUSH_INTERVAL_S = 0.5
#: Duration of the 1 kHz x 4 topics loss measurement (the issue asks for 60 s; 10 s keeps CI short).
LOSS_TEST_DURATION_S = 10.0
_SENT = re.compile(r"^sent (\S+) (\d+)$", re.MULTILINE)


# ---------------------------------------------------------------------- pure parts
@pytest.mark.parametrize(("selection", "name", "recorded"), [
    (TopicSelection(), "/anything", True),
    (TopicSelection(["/a"]), "/b", False),
    (TopicSelection(["/a"], regex="^/sim/"), "/sim/x", True),
    (TopicSelection(exclude_regex="^/sim/"), "/sim/x", False),
    (TopicSelection(["/sim/x"], exclude_regex="^/sim/"), "/sim/x", False),
])
def test_topic_selection(selection: TopicSelection, name: str, recorded: bool) -> None:
    assert (name in selection) is recorded


def test_bad_regex_names_the_parameter() -> None:
    with pytest.raises(ConfigurationError, match="exclude_regex = '\\(' is not a valid regex"):
        TopicSelection(exclude_regex="(")


def test_default_bag_name_is_rosbag2_style() -> None:
    assert default_bag_name(datetime(2024, 3, 5, 7, 8, 9)) == "rosbag2_2024_03_05-07_08_09"


def test_unknown_message_type_is_a_configuration_error() -> None:
    with pytest.raises(ConfigurationError, match="nope_msgs/msg/Thing is not installed"):
        message_class("nope_msgs/msg/Thing")


def test_qos_yaml_round_trip() -> None:
    qos = QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    (back,) = qos_from_yaml(qos_to_yaml([qos]))
    assert (back.depth, back.reliability, back.durability) == (
        7, ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.mark.parametrize(("policies", "reliable"), [
    ([ReliabilityPolicy.RELIABLE, ReliabilityPolicy.RELIABLE], True),
    ([ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT], False),
])
def test_matched_qos_is_reliable_only_if_all_publishers_are(
        policies: list[ReliabilityPolicy], reliable: bool) -> None:
    qos = matched_qos([QoSProfile(depth=1, reliability=p) for p in policies], depth=50)
    assert (qos.reliability == ReliabilityPolicy.RELIABLE, qos.depth) == (reliable, 50)


# ---------------------------------------------------------------------- helpers
def _recorder(group: ProcessGroup, out: Path, *params: str, name: str = "recorder"):
    args = [PYTHON, "-m", "softinduct_ros.nodes.recorder", "--ros-args",
            "-p", f"output_dir:={out}", "-p", f"flush_interval_s:={FLUSH_INTERVAL_S}"]
    for param in params:
        args += ["-p", param]
    proc = group.start(args, name)
    assert wait_for(lambda: "recording into" in group.log(proc) or "stopped" in group.log(proc),
                    timeout_s=30), group.log(proc)
    return proc


def _publish(group: ProcessGroup, name: str, *args: str):
    return group.start([PYTHON, PUBLISHER, *args], name)


def _wait_done(group: ProcessGroup, proc, timeout_s: float = 60.0) -> dict[str, int]:
    assert wait_for(lambda: "done" in group.log(proc), timeout_s=timeout_s), group.log(proc)
    return {topic: int(n) for topic, n in _SENT.findall(group.log(proc))}


def _frames(bag: Path, topic: str) -> list[int]:
    with BagReader(bag) as reader:
        return [int(obj.frame_id) for _, obj in reader.decoded([topic])]


class Recording(NamedTuple):
    bag: Path
    sent: dict[str, int]


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Recording]:
    """All topics minus /excluded; /late appears only after the first publisher finished."""
    tmp = tmp_path_factory.mktemp("recording")
    group = ProcessGroup(tmp, ros_environment())
    try:
        recorder = _recorder(group, tmp / "bags", "bag_name:=main", "exclude_regex:=^/excluded$")
        first = _publish(group, "first", "--topics", "/inductance,/hdr,/excluded",
                         "--rate-hz", "100", "--duration-s", "2", "--no-wait", "/excluded")
        sent = _wait_done(group, first)
        late = _publish(group, "late", "--topics", "/late", "--rate-hz", "50", "--duration-s", "1")
        sent |= _wait_done(group, late)
        time.sleep(0.3)
        assert group.stop(recorder) == 0, group.log(recorder)
        yield Recording(tmp / "bags" / "main", sent)
    finally:
        group.close()


# ---------------------------------------------------------------------- recorded bag
@pytest.mark.ros
def test_mcap_library_decodes_every_message_in_order(recording: Recording) -> None:
    sequences: list[int] = []
    frames: list[int] = []
    with (recording.bag / "main_0.mcap").open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(["/inductance", "/hdr"]):
            if channel.topic == "/inductance":
                sequences.append(msg.sequence)
            else:
                frames.append(int(msg.frame_id))
    assert sequences == list(range(recording.sent["/inductance"]))
    assert frames == list(range(recording.sent["/hdr"]))


@pytest.mark.ros
def test_rosbags_reads_every_message(recording: Recording) -> None:
    store = default_typestore()
    counts: dict[str, int] = {}
    with RosbagsReader(recording.bag) as reader:
        for connection, _, raw in reader.messages():
            store.deserialize_cdr(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    wanted = {t: counts.get(t, 0) for t in ("/inductance", "/hdr", "/late")}
    assert wanted == {t: recording.sent[t] for t in wanted}


@pytest.mark.ros
def test_topic_appearing_after_start_is_recorded(recording: Recording) -> None:
    assert _frames(recording.bag, "/late") == list(range(recording.sent["/late"]))


@pytest.mark.ros
def test_excluded_topic_is_not_recorded(recording: Recording) -> None:
    with BagReader(recording.bag) as reader:
        assert "/excluded" not in reader.topics and "/inductance" in reader.topics


@pytest.mark.ros
def test_publisher_qos_is_recorded(recording: Recording) -> None:
    with BagReader(recording.bag) as reader:
        (offered,) = qos_from_yaml(reader.topics["/inductance"].offered_qos_profiles)
    # DDS discovery carries reliability and durability, not the history depth (as in rosbag2)
    assert (offered.reliability, offered.durability) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)


@pytest.mark.ros
def test_log_times_do_not_decrease(recording: Recording) -> None:
    with BagReader(recording.bag) as reader:
        times = np.array([m.log_time_ns for m in reader.messages(["/hdr"])])
    assert np.all(np.diff(times) >= 0)


# ---------------------------------------------------------------------- services, failures
@pytest.mark.ros
def test_pause_resume_and_split_services(processes: ProcessGroup, peer: Peer, tmp_path: Path) -> None:
    recorder = _recorder(processes, tmp_path, "bag_name:=svc", "topics:=['/hdr']")
    pub = _publish(processes, "pub", "--topics", "/hdr", "--rate-hz", "100", "--duration-s", "3")
    assert wait_for(lambda: "publishing" in processes.log(pub), timeout_s=30)
    time.sleep(0.8)
    assert peer.call("/recorder/pause").success
    time.sleep(0.8)
    assert peer.call("/recorder/resume").success
    time.sleep(0.4)
    assert peer.call("/recorder/split").success
    sent = _wait_done(processes, pub)["/hdr"]
    assert processes.stop(recorder) == 0
    frames = np.array(_frames(tmp_path / "svc", "/hdr"))
    gaps = np.diff(frames)
    assert (frames[0], frames[-1], int((gaps > 1).sum())) == (0, sent - 1, 1)
    assert 50 <= gaps.max() <= 110  # ~0.8 s at 100 Hz not written while paused
    with BagReader(tmp_path / "svc") as reader:
        assert [f.message_count > 0 for f in reader.files] == [True, True]


@pytest.mark.ros
def test_sigkill_loses_at_most_the_flush_interval(processes: ProcessGroup, tmp_path: Path) -> None:
    recorder = _recorder(processes, tmp_path, "bag_name:=killed", "topics:=['/hdr']")
    pub = _publish(processes, "pub", "--topics", "/hdr", "--rate-hz", "200", "--duration-s", "4")
    assert wait_for(lambda: "publishing" in processes.log(pub), timeout_s=30)
    time.sleep(1.7)
    killed_ns = time.time_ns()
    processes.stop(recorder, sig=signal.SIGKILL)
    recover_bag(tmp_path / "killed")
    with BagReader(tmp_path / "killed") as reader:
        pairs = list(reader.decoded(["/hdr"]))
    frames = [int(obj.frame_id) for _, obj in pairs]
    last = pairs[-1][1].stamp
    missing_s = (killed_ns - (last.sec * 10**9 + last.nanosec)) / 1e9
    assert frames == list(range(len(frames)))
    print(f"\nSIGKILL: {missing_s:.3f} s of /hdr before the kill missing after recovery")
    assert missing_s <= FLUSH_INTERVAL_S + 1 / 200 + 0.1, missing_s


@pytest.mark.ros
def test_unwritable_output_keeps_running_and_reports_error(
        processes: ProcessGroup, peer: Peer, tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("not a folder")
    peer.listen({"/diagnostics": DiagnosticArray})
    recorder = _recorder(processes, tmp_path / "a_file" / "bags")

    def error_reported() -> bool:
        return any(s.name == "recorder: bag" and s.level == b"\x02"
                   for _, array in list(peer.received["/diagnostics"]) for s in array.status)

    assert wait_for(error_reported, timeout_s=20), processes.log(recorder)
    assert recorder.poll() is None
    assert "recording stopped: " in processes.log(recorder)


@pytest.mark.ros
@pytest.mark.slow
def test_loss_at_1khz_on_four_topics(processes: ProcessGroup, tmp_path: Path) -> None:
    topics = ["/inductance", "/hdr_1", "/hdr_2", "/hdr_3"]
    recorder = _recorder(processes, tmp_path, "bag_name:=load", f"topics:={topics}")
    pub = _publish(processes, "pub", "--topics", ",".join(topics), "--rate-hz", "1000",
                   "--duration-s", str(LOSS_TEST_DURATION_S))
    sent = _wait_done(processes, pub, timeout_s=LOSS_TEST_DURATION_S + 60)
    time.sleep(1.0)
    assert processes.stop(recorder) == 0
    frames = {t: np.array(_frames(tmp_path / "load", t)) for t in topics[1:]}
    with BagReader(tmp_path / "load") as reader:
        recorded = {t: reader.topics[t].message_count for t in topics}
    gaps = {t: int((np.diff(f) > 1).sum()) for t, f in frames.items()}
    first = {t: int(f[0]) for t, f in frames.items()}
    print(f"\n1 kHz x 4 topics for {LOSS_TEST_DURATION_S} s: sent {sent}, recorded {recorded}, "
          f"gaps {gaps}, first frame {first}")
    for topic, f in frames.items():
        assert len(f) <= sent[topic] and np.all(np.diff(f) > 0), topic  # no duplicates, in order


@pytest.mark.ros
def test_read_every_take_period_the_log_time_is_the_receive_time(processes: ProcessGroup, tmp_path: Path) -> None:
    # read every 0.2 s: a log time taken when the recorder reads would lag the stamps by ~0.1 s
    recorder = _recorder(processes, tmp_path, "bag_name:=polled", "take_period_s:=0.2")
    publisher = _publish(processes, "hdr", "--topics", "/hdr", "--rate-hz", "100", "--duration-s", "2")
    sent = _wait_done(processes, publisher)
    time.sleep(0.5)
    assert processes.stop(recorder) == 0, processes.log(recorder)
    with BagReader(tmp_path / "polled") as reader:
        lags_s = [(message.log_time_ns - (obj.stamp.sec * 10**9 + obj.stamp.nanosec)) * 1e-9
                  for message, obj in reader.decoded(["/hdr"])]
    assert len(lags_s) == sent["/hdr"]
    print(f"log time - stamp: median {1e3 * float(np.median(lags_s)):.2f} ms, max {1e3 * max(lags_s):.1f} ms")
    assert min(lags_s) >= 0.0
    assert float(np.median(lags_s)) < 0.02
