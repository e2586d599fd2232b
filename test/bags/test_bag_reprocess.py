"""bags.reprocess: recomputed lengths follow Eq 4.2, originals are kept, outputs decode without our code."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from softinduct_ros.bags.errors import BagConfigError, BagReadError
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.reprocess import ReprocessConfig, reprocess_bag
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.bench.reprocess import default_config, write_synthetic_bag
from softinduct_ros.control.freshness import FreshnessConfig

#: The synthetic muscles do not agree on one angle (fault detection would flag them): judge validity without it.
NO_FAULTS = replace(default_config(), estimator=replace(default_config().estimator, faults=None))
OUTPUTS = ("/reprocessed/actuator_lengths", "/reprocessed/joint_estimate", "/reprocessed/joint_states")


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """0.4 s of scans at 200 Hz (80) and pressures at 50 Hz (20)."""
    return write_synthetic_bag(tmp_path_factory.mktemp("bags") / "in", 0.4, 200.0)


def _rosbags_messages(bag_dir: Path, topic: str) -> list:
    """Decode ``topic`` with rosbags from the bag's embedded definitions alone."""
    with AnyReader([bag_dir]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=connections)]


def test_changed_slope_changes_lengths_as_eq_4_2_says(bag: Path, tmp_path: Path) -> None:
    config = default_config()
    slope = (-12_000.0, -16_000.0)
    changed = replace(config, calibration=replace(config.calibration, slope_m_per_h=slope))
    reprocess_bag(bag, tmp_path / "a", config)
    reprocess_bag(bag, tmp_path / "b", changed)
    scans = _rosbags_messages(bag, "/inductance")
    inductance = np.array([s.inductance_h[:2] for s in scans])
    before = np.array([m.length_m for m in _rosbags_messages(tmp_path / "a", OUTPUTS[0])])
    after = np.array([m.length_m for m in _rosbags_messages(tmp_path / "b", OUTPUTS[0])])
    np.testing.assert_allclose(after, np.array(slope) * inductance + 0.333628, rtol=0, atol=1e-12)
    np.testing.assert_allclose(after - before, (np.array(slope) + 14_680.0) * inductance, rtol=0, atol=1e-12)


def test_every_original_message_is_kept_byte_for_byte(bag: Path, tmp_path: Path) -> None:
    report = reprocess_bag(bag, tmp_path / "out", default_config())
    with BagReader(bag) as original, BagReader(tmp_path / "out") as output:
        before = [(m.topic, m.log_time_ns, m.data) for m in original.messages()]
        after = [(m.topic, m.log_time_ns, m.data) for m in output.messages(["/inductance", "/pressures"])]
        counts = {name: topic.message_count for name, topic in output.topics.items()}
    assert after == before
    assert counts == {"/inductance": 80, "/pressures": 20, **dict.fromkeys(OUTPUTS, 80)}
    assert report.copied == {"/inductance": 80, "/pressures": 20} and report.scans == 80


def test_recomputed_messages_keep_the_scan_stamp_and_log_time(bag: Path, tmp_path: Path) -> None:
    reprocess_bag(bag, tmp_path / "out", default_config())
    with BagReader(tmp_path / "out") as reader:
        scans = [(m.log_time_ns, o.header) for m, o in reader.decoded(["/inductance"])]
        for topic in OUTPUTS:
            outputs = [(m.log_time_ns, o.header) for m, o in reader.decoded([topic])]
            assert outputs == scans, topic


def test_recomputed_topics_decode_with_the_mcap_library(bag: Path, tmp_path: Path) -> None:
    reprocess_bag(bag, tmp_path / "out", default_config())
    path = next((tmp_path / "out").glob("*.mcap"))
    with path.open("rb") as stream:
        decoded = list(make_reader(stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages(list(OUTPUTS)))
    by_topic = {topic: [m for _, c, _, m in decoded if c.topic == topic] for topic in OUTPUTS}
    assert all(len(v) == 80 for v in by_topic.values())
    estimate = by_topic["/reprocessed/joint_estimate"][-1]
    assert estimate.mode == "revolute" and list(estimate.actuator_names) == ["muscle_1", "muscle_2"]
    assert list(by_topic["/reprocessed/joint_states"][-1].name) == ["position"]
    np.testing.assert_array_equal(by_topic["/reprocessed/joint_states"][-1].position, estimate.position)


def test_recomputed_topics_decode_with_rosbags(bag: Path, tmp_path: Path) -> None:
    reprocess_bag(bag, tmp_path / "out", NO_FAULTS)
    estimates = _rosbags_messages(tmp_path / "out", "/reprocessed/joint_estimate")
    assert len(estimates) == 80
    assert np.isfinite(estimates[-1].position[0]) and estimates[-1].valid[0]  # pressures fresh -> compensated
    assert np.all(np.isfinite(estimates[-1].actuator_force_n))


def test_pressures_older_than_the_timeout_make_the_estimate_invalid(bag: Path, tmp_path: Path) -> None:
    config = replace(NO_FAULTS, pressure_timeout_s=0.001)  # pressures come every 20 ms
    report = reprocess_bag(bag, tmp_path / "out", config)
    estimates = _rosbags_messages(tmp_path / "out", "/reprocessed/joint_estimate")
    fresh = [bool(e.valid[0]) for e in estimates]
    assert all(fresh[::4]) and not any(fresh[1::4])  # valid only on the scans sharing a pressure's log time
    assert report.invalid_estimates == 60


def test_stamp_check_against_log_time_drops_stale_scans(tmp_path: Path) -> None:
    source = write_synthetic_bag(tmp_path / "in", 0.1, 100.0)
    late = tmp_path / "late"
    with BagReader(source) as reader, BagWriter(late) as writer:
        writer.add_topic("/inductance", reader.topics["/inductance"].msgtype)
        for i, message in enumerate(reader.messages(["/inductance"])):
            writer.write(message.topic, message.data, message.log_time_ns + (10**9 if i % 2 else 0))
    config = replace(default_config(), freshness=FreshnessConfig(max_age_s=0.5, max_future_s=0.05))
    report = reprocess_bag(late, tmp_path / "out", config)
    assert (report.scans, report.rejected_scans) == (5, 5)


def test_taken_prefix_is_refused(bag: Path, tmp_path: Path) -> None:
    reprocess_bag(bag, tmp_path / "once", default_config())
    with pytest.raises(BagConfigError, match=r"already has \['/reprocessed/actuator_lengths'.*another --prefix"):
        reprocess_bag(tmp_path / "once", tmp_path / "twice", default_config())
    reprocess_bag(tmp_path / "once", tmp_path / "twice", replace(default_config(), prefix="/second"))


def test_bag_without_scans_is_refused(bag: Path, tmp_path: Path) -> None:
    with pytest.raises(BagConfigError, match=r"has no /scans topic .*--inductance-topic"):
        reprocess_bag(bag, tmp_path / "out", replace(default_config(), inductance_topic="/scans"))


def test_non_empty_output_is_refused(bag: Path, tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "keep.txt").write_text("mine")
    with pytest.raises(BagConfigError, match="exists and is not empty"):
        reprocess_bag(bag, tmp_path / "out", default_config())
    assert (tmp_path / "out" / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("prefix", ["reprocessed", "/", "/a b", "//x"])
def test_bad_prefix_is_refused(prefix: str) -> None:
    with pytest.raises(BagConfigError, match="must be a topic namespace"):
        replace(default_config(), prefix=prefix)


def test_wrong_joint_name_count_is_refused() -> None:
    with pytest.raises(BagConfigError, match=r"joint_names needs 1 name\(s\) in revolute mode"):
        ReprocessConfig(default_config().calibration, default_config().estimator, ("a", "b"))


def test_undecodable_scan_is_a_read_error_and_leaves_no_output(tmp_path: Path) -> None:
    broken = tmp_path / "broken"
    with BagWriter(broken) as writer:
        writer.add_topic("/inductance", "softinduct_msgs/msg/InductanceArray")
        writer.write("/inductance", b"\x00\x01\x00\x00\x05", 1)
    with pytest.raises(BagReadError, match="on /inductance does not decode as softinduct_msgs/msg/InductanceArray"):
        reprocess_bag(broken, tmp_path / "out", default_config())
    assert not (tmp_path / "out").exists()
