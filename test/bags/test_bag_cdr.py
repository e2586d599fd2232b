"""bags.cdr against rosbags' serializer and deserializer, byte for byte, empty and non-empty arrays."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from softinduct_ros.bags import cdr
from softinduct_ros.bags.errors import BagReadError
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.estimation.joint import JointOutput

STORE = default_typestore()
TYPES = STORE.types
CASES = [(frame, n) for frame in ("", "sim", "abcd") for n in (0, 1, 3)]


def _header(frame: str) -> Any:
    return TYPES["std_msgs/msg/Header"](stamp=TYPES["builtin_interfaces/msg/Time"](sec=5, nanosec=7), frame_id=frame)


def _scan_bytes(frame: str, n: int) -> tuple[Any, bytes]:
    message = TYPES[cdr.INDUCTANCE_TYPE](
        header=_header(frame), channel_names=["c" * (i + 1) for i in range(n)], data_codes=np.arange(n, dtype=np.uint32),
        frequency_hz=np.ones(n), inductance_h=np.arange(n) * 1e-6, error_flags=np.arange(n, dtype=np.uint8), sequence=9)
    return message, bytes(STORE.serialize_cdr(message, cdr.INDUCTANCE_TYPE))


@pytest.mark.parametrize(("frame", "n"), CASES)
def test_scan_decodes_as_rosbags_encodes_it(frame: str, n: int) -> None:
    message, data = _scan_bytes(frame, n)
    scan = cdr.decode_scan(data)
    assert (scan.stamp_sec, scan.stamp_nanosec) == (5, 7)
    assert scan.channel_names == list(message.channel_names)
    np.testing.assert_array_equal(scan.inductance_h, message.inductance_h)
    np.testing.assert_array_equal(scan.error_flags, message.error_flags)


@pytest.mark.parametrize(("frame", "n"), CASES)
def test_pressures_decode_as_rosbags_encodes_them(frame: str, n: int) -> None:
    message = TYPES[cdr.PRESSURES_TYPE](header=_header(frame), names=[f"m{i}" for i in range(n)],
                                        pressure_pa=np.arange(n) * 1e5)
    decoded = cdr.decode_pressures(bytes(STORE.serialize_cdr(message, cdr.PRESSURES_TYPE)))
    assert decoded.names == list(message.names)
    np.testing.assert_array_equal(decoded.pressure_pa, message.pressure_pa)


@pytest.mark.parametrize(("frame", "n"), CASES)
def test_lengths_encode_as_rosbags(frame: str, n: int) -> None:
    header = cdr.decode_scan(_scan_bytes(frame, n)[1]).header_bytes
    message = TYPES[cdr.ACTUATOR_LENGTHS_TYPE](header=_header(frame), names=[f"a{i}" for i in range(n)],
                                               length_m=np.arange(n) * 0.1, velocity_m_per_s=np.full(n, np.nan),
                                               valid=np.arange(n) % 2 == 0)
    ours = cdr.encode_lengths(header, message.names, message.length_m, message.valid)
    assert ours == bytes(STORE.serialize_cdr(message, cdr.ACTUATOR_LENGTHS_TYPE))


@pytest.mark.parametrize(("frame", "n"), CASES)
def test_joint_state_encodes_as_rosbags(frame: str, n: int) -> None:
    header = cdr.decode_scan(_scan_bytes(frame, n)[1]).header_bytes
    message = TYPES[cdr.JOINT_STATE_TYPE](header=_header(frame), name=[f"j{i}" for i in range(n)],
                                          position=np.arange(n) * 1.0, velocity=np.arange(n) * 2.0, effort=np.zeros(0))
    ours = cdr.encode_joint_state(header, message.name, message.position, message.velocity)
    assert ours == bytes(STORE.serialize_cdr(message, cdr.JOINT_STATE_TYPE))


@pytest.mark.parametrize(("frame", "n"), CASES)
def test_joint_estimate_encodes_as_rosbags(frame: str, n: int) -> None:
    header = cdr.decode_scan(_scan_bytes(frame, n)[1]).header_bytes
    out = JointOutput(np.arange(n) * 1.0, np.arange(n) * 0.5, np.ones(n, bool), np.arange(n) * 3.0, np.full(n, np.nan),
                      np.arange(n) * 4.0, np.zeros(n, bool), (1.0, 2.0, 3.0, 4.0), (5.0, 6.0), "x" * n)
    message = TYPES[cdr.JOINT_ESTIMATE_TYPE](
        header=_header(frame), mode="revolute"[: n + 3], joint_names=[f"j{i}" for i in range(n)],
        position=out.position, velocity=out.velocity, valid=out.valid, actuator_names=[f"m{i}" for i in range(n)],
        actuator_position=out.actuator_position, actuator_force_n=out.actuator_force_n,
        connection_stretch_m=out.connection_stretch_m, actuator_healthy=out.actuator_healthy, u_a=1.0, v_a=2.0,
        u_b=3.0, v_b=4.0, lateral_offset_x_m=5.0, lateral_offset_y_m=6.0, status_message="x" * n)
    ours = cdr.encode_joint_estimate(header, message.mode, message.joint_names, message.actuator_names, out)
    assert ours == bytes(STORE.serialize_cdr(message, cdr.JOINT_ESTIMATE_TYPE))


@pytest.mark.parametrize("cut", [3, 10, 30, -6])
def test_truncated_scan_is_a_read_error(cut: int) -> None:
    data = _scan_bytes("sim", 3)[1]
    with pytest.raises(BagReadError, match="a message on /x does not decode as softinduct_msgs/msg/InductanceArray"):
        cdr.decode_scan(data[:cut], "/x")


def test_big_endian_cdr_is_refused() -> None:
    data = b"\x00\x00\x00\x00" + _scan_bytes("sim", 1)[1][4:]
    with pytest.raises(BagReadError, match="not little-endian CDR"):
        cdr.decode_scan(data)
