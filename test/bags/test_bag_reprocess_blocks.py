"""bags.reprocess in blocks: the recomputed bytes equal the per-message pipeline's, whatever the block size,
layout or file split; the output (overlapping chunks) reads back in log-time order with mcap and rosbags."""

from __future__ import annotations

import itertools
import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from softinduct_ros.bags import cdr
from softinduct_ros.bags.errors import BagReadError
from softinduct_ros.bags.reader import BagReader
from softinduct_ros.bags.reprocess import ReprocessConfig, reprocess_bag
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter
from softinduct_ros.bench.reprocess import default_config, write_synthetic_bag
from softinduct_ros.control.freshness import FreshnessConfig, StampVerdict, judge_stamp
from softinduct_ros.estimation.joint import InputPicker, JointEstimator, JointMode
from softinduct_ros.estimation.lengths import lengths_from_scan

OUTPUTS = ("/reprocessed/actuator_lengths", "/reprocessed/joint_estimate", "/reprocessed/joint_states")


def _oracle(bag: Path, config: ReprocessConfig) -> dict[str, list[tuple[int, bytes]]]:
    """The calibration and joint_estimator nodes' callbacks, message by message (the per-step reference)."""
    est, cal = config.estimator, config.calibration
    estimator, pick, pick_p = JointEstimator(est), InputPicker(est.input_names), InputPicker(est.input_names)
    latest: tuple[int, list[float]] | None = None
    out: dict[str, list[tuple[int, bytes]]] = {t: [] for t in OUTPUTS}
    with BagReader(bag) as reader:
        for m in reader.messages():
            if m.topic == config.pressures_topic:
                p = cdr.decode_pressures(m.data)
                latest = (m.log_time_ns, pick_p.pick(p.names, p.pressure_pa.tolist()))
            if m.topic != config.inductance_topic:
                continue
            scan = cdr.decode_scan(m.data)
            stamp = scan.stamp_sec * 10**9 + scan.stamp_nanosec
            if config.freshness and judge_stamp(stamp, m.log_time_ns, config.freshness) is not StampVerdict.FRESH:
                continue
            lengths = lengths_from_scan(cal, scan.channel_names, scan.inductance_h, scan.error_flags)
            fresh = latest is not None and m.log_time_ns - latest[0] <= round(config.pressure_timeout_s * 1e9)
            pressures = latest[1] if fresh else [math.nan] * 2
            x = pick.pick(cal.actuator_names, lengths.length_m.tolist(), lengths.valid.tolist())
            if est.revolute.compensate and not all(math.isfinite(v) for v in pressures):
                x = [math.nan] * 2
            o = estimator.step(scan.stamp_sec + scan.stamp_nanosec * 1e-9, x, pressures)
            h = scan.header_bytes
            out[OUTPUTS[0]].append((m.log_time_ns, cdr.encode_lengths(h, cal.actuator_names, lengths.length_m,
                                                                       lengths.valid)))
            out[OUTPUTS[1]].append((m.log_time_ns, cdr.encode_joint_estimate(h, "revolute", config.joint_names,
                                                                              est.input_names, o)))
            out[OUTPUTS[2]].append((m.log_time_ns, cdr.encode_joint_state(h, config.joint_names, o.position,
                                                                           o.velocity)))
    return out


def _written(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    with BagReader(bag) as reader:
        return {t: [(m.log_time_ns, m.data) for m in reader.messages([t])] for t in OUTPUTS}


def _config() -> ReprocessConfig:
    base = default_config()
    return replace(base, pressure_timeout_s=0.012, freshness=FreshnessConfig(max_age_s=0.5, max_future_s=0.05))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """1.5 s at 200 Hz: the muscles disagree (faults flagged), the pressure gate opens and closes."""
    return write_synthetic_bag(tmp_path_factory.mktemp("blocks") / "in", 1.5, 200.0)


@pytest.mark.parametrize("block_messages", [7, 64, 100_000])
def test_recomputed_bytes_equal_the_per_message_pipeline_for_any_block_size(synthetic: Path, tmp_path: Path,
                                                                            block_messages: int) -> None:
    reprocess_bag(synthetic, tmp_path / "out", _config(), block_messages=block_messages)
    assert _written(tmp_path / "out") == _oracle(synthetic, _config())


def _write(bag_dir: Path, messages: list[tuple[str, str, int, bytes]], order: list[str], **options: object) -> Path:
    with BagWriter(bag_dir, **options) as writer:
        for topic in order:
            writer.add_topic(topic, next(t for n, t, _, _ in messages if n == topic))
        for topic, _, log_time_ns, data in messages:
            writer.write(topic, data, log_time_ns)
    return bag_dir


def _irregular_messages(count: int) -> list[tuple[str, str, int, bytes]]:
    """Scans whose frame ids, channel orders and counts change; pressures with names in varying order."""
    store = default_typestore()
    types = store.types
    rng = np.random.default_rng(4)
    out = []
    for i in range(count):
        ns = 1_700_000_000_000_000_000 + i * 5_000_000
        header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
            sec=ns // 10**9, nanosec=ns % 10**9), frame_id="ldc" + "x" * (i % 3))
        names = ["muscle_1", "muscle_2", "spare"] if i % 4 else ["spare", "muscle_2", "muscle_1"]
        inductance = rng.uniform(2.9e-6, 7.0e-6, 3)
        scan = types[cdr.INDUCTANCE_TYPE](header=header, channel_names=names, data_codes=np.zeros(3, np.uint32),
                                          frequency_hz=np.ones(3), inductance_h=inductance,
                                          error_flags=np.array([i % 7 == 0, 0, 0], np.uint8), sequence=i)
        if i % 3 == 0:
            pnames = ["muscle_1", "muscle_2"] if i % 2 else ["muscle_2", "muscle_1"]
            pressure = types[cdr.PRESSURES_TYPE](header=header, names=pnames, pressure_pa=rng.uniform(5e4, 3e5, 2))
            out.append(("/pressures", cdr.PRESSURES_TYPE, ns, bytes(store.serialize_cdr(pressure, cdr.PRESSURES_TYPE))))
        out.append(("/inductance", cdr.INDUCTANCE_TYPE, ns, bytes(store.serialize_cdr(scan, cdr.INDUCTANCE_TYPE))))
    return out


def test_scans_of_changing_layouts_are_decoded_and_encoded_message_by_message(tmp_path: Path) -> None:
    bag = _write(tmp_path / "in", _irregular_messages(120), ["/inductance", "/pressures"])
    config = replace(default_config(), pressure_timeout_s=0.02)
    reprocess_bag(bag, tmp_path / "out", config, block_messages=50)
    assert _written(tmp_path / "out") == _oracle(bag, config)


def test_files_with_different_channel_ids_are_rewritten_with_one_numbering(tmp_path: Path) -> None:
    messages = _irregular_messages(80)
    folder = tmp_path / "joined"
    folder.mkdir()
    for k, (part, order) in enumerate([(messages[:50], ["/inductance", "/pressures"]),
                                       (messages[50:], ["/pressures", "/inductance"])]):
        _write(tmp_path / f"part{k}", part, order, compression=bool(k))
        shutil.copy(next((tmp_path / f"part{k}").glob("*.mcap")), folder / f"joined_{k}.mcap")
    config = replace(default_config(), pressure_timeout_s=0.02)
    reprocess_bag(folder, tmp_path / "out", config, block_messages=30)
    with BagReader(folder) as before, BagReader(tmp_path / "out") as after:
        assert [(m.topic, m.log_time_ns, m.data) for m in before.messages()] == \
            [(m.topic, m.log_time_ns, m.data) for m in after.messages(["/inductance", "/pressures"])]
    assert _written(tmp_path / "out") == _oracle(folder, config)


def test_overlapping_chunks_read_in_log_time_order_with_mcap_and_rosbags(synthetic: Path, tmp_path: Path) -> None:
    reprocess_bag(synthetic, tmp_path / "out", default_config(), block_messages=64)
    with next((tmp_path / "out").glob("*.mcap")).open("rb") as stream:
        mcap_times = [(c.topic, m.log_time) for _, c, m in make_reader(stream).iter_messages(log_time_order=True)]
    with AnyReader([tmp_path / "out"]) as reader:
        rosbags_times = [(c.topic, t) for c, t, _ in reader.messages()]
    with BagReader(synthetic) as original:
        expected = len(list(original.messages())) + 3 * original.topics["/inductance"].message_count
    for times in (mcap_times, rosbags_times):
        assert len(times) == expected
        assert all(a[1] <= b[1] for a, b in itertools.pairwise(times))
        assert {topic: sum(1 for t, _ in times if t == topic) for topic in OUTPUTS} == dict.fromkeys(OUTPUTS, 300)


def test_metadata_counts_and_compression_follow_the_input(synthetic: Path, tmp_path: Path) -> None:
    reprocess_bag(synthetic, tmp_path / "out", default_config())
    with BagReader(tmp_path / "out") as reader:
        metadata = reader.metadata
        compressions = {f.compression for f in reader.files}
        counts = {t["topic_metadata"]["name"]: t["message_count"] for t in metadata["topics_with_message_count"]}
        assert metadata["message_count"] == reader.message_count == sum(counts.values())
        assert metadata["duration"]["nanoseconds"] == reader.end_ns - reader.start_ns
    assert compressions == {"zstd"} and counts["/reprocessed/joint_states"] == 300


def test_a_corrupted_chunk_is_one_read_error_and_leaves_no_output(synthetic: Path, tmp_path: Path) -> None:
    bag = tmp_path / "damaged"
    shutil.copytree(synthetic, bag)
    path = next(bag.glob("*.mcap"))
    with BagReader(synthetic) as reader:
        chunk = reader.summaries[0].chunk_indexes[0]
    data = bytearray(path.read_bytes())
    data[chunk.chunk_start_offset + 200] ^= 0xFF  # inside the compressed records
    path.write_bytes(bytes(data))
    with pytest.raises(BagReadError, match="cannot read .*damaged"):
        reprocess_bag(bag, tmp_path / "out", default_config())
    assert not (tmp_path / "out").exists()


def test_inductance_mode_runs_step_by_step_with_the_same_lengths(synthetic: Path, tmp_path: Path) -> None:
    base = default_config()
    estimator = replace(base.estimator, mode=JointMode.CONTINUUM_INDUCTANCE)
    reprocess_bag(synthetic, tmp_path / "out", replace(base, estimator=estimator), block_messages=100)
    assert _written(tmp_path / "out")[OUTPUTS[0]] == _oracle(synthetic, base)[OUTPUTS[0]]


def test_a_block_whose_scans_are_all_stale_writes_no_recomputed_messages(tmp_path: Path) -> None:
    scans = [m for m in _irregular_messages(40) if m[0] == "/inductance"]
    messages = [(t, m, ns + 10**9 * (i >= 20), d) for i, (t, m, ns, d) in enumerate(scans)]
    bag = _write(tmp_path / "in", messages, ["/inductance"])
    config = replace(default_config(), freshness=FreshnessConfig(max_age_s=0.5, max_future_s=0.05))
    report = reprocess_bag(bag, tmp_path / "out", config, block_messages=10)
    assert (report.scans, report.rejected_scans) == (20, 20)
    assert _written(tmp_path / "out") == _oracle(bag, config)
