"""bags.chunks: message tables from chunks, with or without message indexes, merged in BagReader's order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import IndexType, Writer

from softinduct_ros.bags.chunks import iter_blocks, read_chunk
from softinduct_ros.bags.reader import BagReader


def _mcap(path: Path, log_times: list[int], index_types: IndexType = IndexType.ALL, chunk_size: int = 200) -> Path:
    """Messages on two channels at ``log_times`` (in that write order), small chunks that overlap in time."""
    with path.open("wb") as stream:
        writer = Writer(stream, chunk_size=chunk_size, index_types=index_types)
        writer.start(profile="ros2")
        schema = writer.register_schema("std_msgs/msg/Empty", "ros2msg", b"")
        channels = [writer.register_channel(f"/t{k}", "cdr", schema) for k in range(2)]
        for i, t in enumerate(log_times):
            writer.add_message(channels[i % 2], t, i.to_bytes(4, "little") * (1 + i % 3), t)
        writer.finish()
    return path


def _summary(path: Path):
    with path.open("rb") as stream:
        return make_reader(stream).get_summary()


def test_a_chunk_without_message_indexes_is_walked(tmp_path: Path) -> None:
    path = _mcap(tmp_path / "a.mcap", list(range(100, 130)), IndexType.CHUNK, chunk_size=1 << 20)
    summary = _summary(path)
    assert not summary.chunk_indexes[0].message_index_offsets
    with path.open("rb") as stream:
        _, messages = read_chunk(stream, path, 0, summary.chunk_indexes[0])
    assert messages.log_time_ns.tolist() == list(range(100, 130))
    assert messages.data_length.tolist() == [4 * (1 + i % 3) for i in range(30)]


@pytest.mark.parametrize("block_messages", [1, 5, 1000])
def test_blocks_of_overlapping_out_of_order_chunks_come_in_the_readers_order(tmp_path: Path,
                                                                           block_messages: int) -> None:
    rng = np.random.default_rng(0)
    times = (np.arange(120) * 10 + rng.integers(-40, 40, 120)).tolist()  # jitter across chunk boundaries
    times[7] = times[8] = times[9]  # ties
    path = _mcap(tmp_path / "b.mcap", times)
    with BagReader(path) as reader, path.open("rb") as stream:
        expected = [(m.log_time_ns, m.data) for m in reader.messages()]
        blocks = list(iter_blocks([stream], [path], reader.summaries, block_messages))
    got = [(t, b.buffer[o:o + n].tobytes()) for b in blocks
           for t, o, n in zip(b.log_time_ns.tolist(), b.data_offset.tolist(), b.data_length.tolist())]
    assert got == expected
    assert sum(len(b.chunks) for b in blocks) == len(_summary(path).chunk_indexes)
