"""Shared fixtures of the bag tests: a typestore and a small multi-topic bag with known content."""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

QOS_RELIABLE = """- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline: {sec: 0, nsec: 0}
  lifespan: {sec: 0, nsec: 0}
  liveliness: automatic
  liveliness_lease_duration: {sec: 0, nsec: 0}
  avoid_ros_namespace_conventions: false"""

TOPICS = {
    "/inductance": "softinduct_msgs/msg/InductanceArray",
    "/header": "std_msgs/msg/Header",
    "/pressures": "softinduct_msgs/msg/PressureArray",
    "/estop": "std_msgs/msg/Bool",
}


class Written(NamedTuple):
    """One message written to the sample bag."""

    topic: str
    msgtype: str
    log_time_ns: int
    message: Any


def make_message(msgtype: str, index: int) -> Any:
    """Return message ``index`` of a deterministic sequence of ``msgtype``."""
    store = default_typestore()
    types = store.types
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=1_700_000_000 + index, nanosec=index * 1000),
        frame_id=f"frame{index % 3}",
    )
    if msgtype == "std_msgs/msg/Header":
        return header
    if msgtype == "std_msgs/msg/Bool":
        return types[msgtype](data=bool(index % 2))
    if msgtype == "softinduct_msgs/msg/PressureArray":
        return types[msgtype](
            header=header, names=["m1", "m2"], pressure_pa=np.array([1e5 + index, 2e5 - index])
        )
    return types[msgtype](
        header=header,
        channel_names=["ch0", "ch1", "ch2"],
        data_codes=np.array([index, index + 1, 0x0FFFFFFF], dtype=np.uint32),
        frequency_hz=np.array([3.0e6, 3.1e6, 3.2e6]) + index,
        inductance_h=np.array([2.96e-6, 4.0e-6, np.nan]) * (1 + index * 1e-3),
        error_flags=np.array([0, 1, 2], dtype=np.uint8),
        sequence=index,
    )


def serialize(message: Any, msgtype: str) -> bytes:
    """Return the CDR bytes of ``message``."""
    return bytes(default_typestore().serialize_cdr(message, msgtype))


def write_sample_bag(bag_dir: Path, count: int = 40, **options: Any) -> list[Written]:
    """Write ``count`` messages per topic at 100 Hz, interleaved; return them in write order."""
    written: list[Written] = []
    with BagWriter(bag_dir, **options) as writer:
        for name, msgtype in TOPICS.items():
            writer.add_topic(name, msgtype, QOS_RELIABLE if name == "/estop" else "")
        for index in range(count):
            for offset, (name, msgtype) in enumerate(TOPICS.items()):
                message = make_message(msgtype, index)
                log_time_ns = 1_700_000_000_000_000_000 + index * 10_000_000 + offset * 1000
                writer.write(name, serialize(message, msgtype), log_time_ns)
                written.append(Written(name, msgtype, log_time_ns, message))
    return written


def assert_same_message(actual: Any, expected: Any) -> None:
    """Compare two message objects field by field (NaN == NaN, arrays elementwise)."""
    _, fields = default_typestore().fielddefs[expected.__msgtype__]  # constants excluded
    for name, _ in fields:
        want, got = getattr(expected, name), getattr(actual, name)
        if hasattr(want, "__dataclass_fields__"):
            assert_same_message(got, want)
        elif isinstance(want, np.ndarray):
            if isinstance(got, bytes | bytearray):  # mcap_ros2 decodes uint8[] as bytes
                got = np.frombuffer(got, np.uint8)
            np.testing.assert_array_equal(np.asarray(got), want)
        else:
            assert got == want, name
