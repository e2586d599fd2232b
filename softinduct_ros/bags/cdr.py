"""Direct CDR codec of the fixed-layout messages that ``bag reprocess`` reads and writes.

rosbags decodes any type into dataclasses (about 11 us for a 4-channel ``InductanceArray``) and
serializes from dataclass objects that must be built first; the reprocessing loop needs only a
few fields of two input types and writes three output types whose layout is fixed by their
``.msg`` files. This module reads and writes those bytes directly (little-endian XCDR1, the
``00 01 00 00`` encapsulation every ROS 2 rmw writes): ``std_msgs/Header`` first, then the fields
in ``.msg`` order, each aligned to its size relative to the end of the 4-byte encapsulation;
a sequence is a uint32 count followed by its elements (doubles 8-byte aligned when the sequence
is non-empty); a string is a uint32 length including the terminating NUL. The tests check every
function against rosbags' serializer and deserializer byte for byte.

The header of an output message is the input scan's header bytes copied verbatim (stamp and
frame_id), as the nodes copy ``msg.header``; since the header is the first field of every type
here, its bytes need no re-alignment.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.bags.errors import BagReadError
from softinduct_ros.estimation.joint import JointOutput

__all__ = [
    "ACTUATOR_LENGTHS_TYPE",
    "INDUCTANCE_TYPE",
    "JOINT_ESTIMATE_TYPE",
    "JOINT_STATE_TYPE",
    "PRESSURES_TYPE",
    "Layout",
    "Pressures",
    "Scan",
    "decode_pressures",
    "decode_scan",
    "encode_joint_estimate",
    "encode_joint_state",
    "encode_lengths",
    "joint_estimate_writer",
    "joint_state_writer",
    "lengths_writer",
    "pressures_layout",
    "scan_layout",
    "string_suffix",
]

INDUCTANCE_TYPE = "softinduct_msgs/msg/InductanceArray"
PRESSURES_TYPE = "softinduct_msgs/msg/PressureArray"
ACTUATOR_LENGTHS_TYPE = "softinduct_msgs/msg/ActuatorLengthArray"
JOINT_ESTIMATE_TYPE = "softinduct_msgs/msg/JointEstimate"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"

_LITTLE_ENDIAN_CDR = b"\x00\x01\x00\x00"
_U32 = struct.Struct("<I")
_F8 = np.dtype("<f8")
_STAMP = struct.Struct("<iI")


class Scan(NamedTuple):
    """The fields of an ``InductanceArray`` the pipeline uses (arrays are read-only views)."""

    stamp_sec: int
    stamp_nanosec: int
    header_bytes: bytes
    channel_names: list[str]
    inductance_h: NDArray[np.float64]
    error_flags: NDArray[np.uint8]


class Pressures(NamedTuple):
    """The fields of a ``PressureArray``."""

    names: list[str]
    pressure_pa: NDArray[np.float64]


class _Cursor:
    """Reads CDR fields from ``data``; offsets count from the end of the encapsulation."""

    def __init__(self, data: bytes) -> None:
        if data[:4] != _LITTLE_ENDIAN_CDR:
            raise ValueError(f"encapsulation {data[:4].hex()} is not little-endian CDR (00010000)")
        self.data = memoryview(data)[4:]
        self.pos = 0
        self.spans: list[tuple[int, int]] = []  # (offset in the message, bytes) of every array read

    def u32(self) -> int:
        self.pos += -self.pos % 4
        (value,) = _U32.unpack_from(self.data, self.pos)
        self.pos += 4
        return value

    def string(self) -> str:
        size = self.u32()
        if size == 0 or self.pos + size > len(self.data):
            raise ValueError(f"string of {size} bytes at offset {self.pos} does not fit")
        text = bytes(self.data[self.pos:self.pos + size - 1]).decode("utf-8")
        self.pos += size
        return text

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.u32())]

    def array(self, dtype: str, itemsize: int) -> np.ndarray:
        count = self.u32()
        if count:
            self.pos += -self.pos % itemsize
        values = np.frombuffer(self.data, dtype, count, self.pos)
        self.spans.append((4 + self.pos, count * itemsize))
        self.pos += count * itemsize
        return values

    def header(self) -> tuple[int, int, bytes]:
        sec, nanosec = _STAMP.unpack_from(self.data, 0)
        self.pos = 8
        self.string()
        return sec, nanosec, bytes(self.data[:self.pos])


def _decode_error(topic: str, msgtype: str, err: Exception) -> BagReadError:
    return BagReadError(f"a message on {topic} does not decode as {msgtype}: {err} (corrupted bag?)")


def decode_scan(data: bytes, topic: str = "/inductance") -> Scan:
    """Decode a ``softinduct_msgs/msg/InductanceArray``.

    Raises:
        BagReadError: the bytes are not a valid message of that type (names ``topic``).
    """
    try:
        cursor = _Cursor(data)
        sec, nanosec, header = cursor.header()
        names = cursor.strings()
        cursor.array("<u4", 4)  # data_codes
        cursor.array("<f8", 8)  # frequency_hz
        inductance = cursor.array("<f8", 8)
        flags = cursor.array("u1", 1)
        cursor.u32()  # sequence
    except (ValueError, struct.error, UnicodeDecodeError) as err:
        raise _decode_error(topic, INDUCTANCE_TYPE, err) from err
    return Scan(sec, nanosec, header, names, inductance, flags)


class Layout(NamedTuple):
    """Where a message's fields lie (byte offsets from the start of the CDR bytes).

    Attributes:
        header_end: end of ``std_msgs/Header`` (the stamp is bytes 4-12, ``frame_id`` follows).
        frame_id: (offset, bytes) of the frame id's characters.
        spans: (offset, bytes) of each array field read, in field order.
        names: the message's name sequence (channel or pressure names).
        size: bytes of the message.
    """

    header_end: int
    frame_id: tuple[int, int]
    spans: list[tuple[int, int]]
    names: list[str]
    size: int


def _layout(cursor: _Cursor, header_end: int, names: list[str], size: int) -> Layout:
    frame_start = 4 + 8 + 4  # encapsulation, stamp, frame_id length
    return Layout(4 + header_end, (frame_start, header_end - 12 - 1), cursor.spans, names, size)


def scan_layout(data: bytes, topic: str = "/inductance") -> Layout:
    """The :class:`Layout` of one ``InductanceArray``: spans data_codes, frequency_hz, inductance_h,
    error_flags, sequence.

    Raises:
        BagReadError: the bytes are not a valid message of that type.
    """
    try:
        cursor = _Cursor(data)
        cursor.header()
        header_end = cursor.pos
        names = cursor.strings()
        for dtype, size in (("<u4", 4), ("<f8", 8), ("<f8", 8), ("u1", 1)):
            cursor.array(dtype, size)
        cursor.u32()
        cursor.spans.append((cursor.pos, 4))  # sequence
    except (ValueError, struct.error, UnicodeDecodeError) as err:
        raise _decode_error(topic, INDUCTANCE_TYPE, err) from err
    return _layout(cursor, header_end, names, len(data))


def pressures_layout(data: bytes, topic: str = "/pressures") -> Layout:
    """The :class:`Layout` of one ``PressureArray`` (span: pressure_pa)."""
    try:
        cursor = _Cursor(data)
        cursor.header()
        header_end = cursor.pos
        names = cursor.strings()
        cursor.array("<f8", 8)
    except (ValueError, struct.error, UnicodeDecodeError) as err:
        raise _decode_error(topic, PRESSURES_TYPE, err) from err
    return _layout(cursor, header_end, names, len(data))


def decode_pressures(data: bytes, topic: str = "/pressures") -> Pressures:
    """Decode a ``softinduct_msgs/msg/PressureArray``.

    Raises:
        BagReadError: the bytes are not a valid message of that type (names ``topic``).
    """
    try:
        cursor = _Cursor(data)
        cursor.header()
        return Pressures(cursor.strings(), cursor.array("<f8", 8))
    except (ValueError, struct.error, UnicodeDecodeError) as err:
        raise _decode_error(topic, PRESSURES_TYPE, err) from err


class _Writer:
    """Appends CDR fields after a copied header."""

    def __init__(self, header_bytes: bytes) -> None:
        self.buf = bytearray(_LITTLE_ENDIAN_CDR)
        self.buf += header_bytes
        self.spans: list[tuple[int, int]] = []  # (offset, bytes) of every value array written

    def _values(self, raw: bytes) -> None:
        self.spans.append((len(self.buf), len(raw)))
        self.buf += raw

    def _align(self, size: int) -> None:
        pad = -(len(self.buf) - 4) % size
        if pad:
            self.buf += bytes(pad)

    def u32(self, value: int) -> None:
        self._align(4)
        self.buf += _U32.pack(value)

    def string(self, text: str) -> None:
        raw = text.encode("utf-8")
        self.u32(len(raw) + 1)
        self.buf += raw
        self.buf += b"\x00"

    def strings(self, items: Sequence[str]) -> None:
        self._align(4)  # the block is cached per names and start offset (names repeat every message)
        self.buf += _strings_block(tuple(items), (len(self.buf) - 4) % 4)

    def doubles(self, values: ArrayLike) -> None:
        array = values if isinstance(values, np.ndarray) and values.dtype == _F8 and values.ndim == 1 \
            else np.asarray(values, dtype="<f8").reshape(-1)
        self.u32(array.size)
        if array.size:
            self._align(8)
        self._values(array.tobytes())

    def bools(self, values: ArrayLike) -> None:
        array = values if isinstance(values, np.ndarray) and values.dtype == np.bool_ and values.ndim == 1 \
            else np.asarray(values, dtype=bool).reshape(-1)
        self.u32(array.size)
        self._values(array.tobytes())

    def fixed_doubles(self, *values: float) -> None:
        self._align(8)
        self._values(struct.pack(f"<{len(values)}d", *values))

    def finish(self) -> bytes:
        return bytes(self.buf)


@functools.lru_cache(maxsize=64)
def _strings_block(items: tuple[str, ...], start: int) -> bytes:
    """A string sequence's bytes when it starts ``start`` bytes past a 4-byte boundary (0 here)."""
    writer = _Writer(b"")
    writer.buf += bytes(start)
    writer.u32(len(items))
    for item in items:
        writer.string(item)
    return bytes(writer.buf[4 + start:])


def lengths_writer(header_bytes: bytes, names: Sequence[str], length_m: ArrayLike, valid: ArrayLike) -> _Writer:
    """:func:`encode_lengths` before ``finish``: value spans ``length_m``, ``velocity_m_per_s``, ``valid``."""
    out = _Writer(header_bytes)
    out.strings(names)
    out.doubles(length_m)
    out.doubles(_nans(len(names)))
    out.bools(valid)
    return out


def encode_lengths(header_bytes: bytes, names: Sequence[str], length_m: ArrayLike, valid: ArrayLike) -> bytes:
    """``ActuatorLengthArray`` as the calibration node publishes it (``velocity_m_per_s`` NaN)."""
    return lengths_writer(header_bytes, names, length_m, valid).finish()


@functools.lru_cache(maxsize=8)
def _nans(size: int) -> NDArray[np.float64]:
    return np.full(size, np.nan)


def joint_state_writer(header_bytes: bytes, names: Sequence[str], position: ArrayLike, velocity: ArrayLike
                       ) -> _Writer:
    """:func:`encode_joint_state` before ``finish``: value spans ``position``, ``velocity``, ``effort``."""
    out = _Writer(header_bytes)
    out.strings(names)
    out.doubles(position)
    out.doubles(velocity)
    out.doubles(())
    return out


def encode_joint_state(header_bytes: bytes, names: Sequence[str], position: ArrayLike, velocity: ArrayLike) -> bytes:
    """``sensor_msgs/JointState`` as the joint_estimator node publishes it (no effort)."""
    return joint_state_writer(header_bytes, names, position, velocity).finish()


def joint_estimate_writer(header_bytes: bytes, mode: str, joint_names: Sequence[str],
                          actuator_names: Sequence[str], estimate: JointOutput) -> _Writer:
    """:func:`encode_joint_estimate` without ``status_message`` and ``finish``: value spans in field order
    (position, velocity, valid, actuator_position, actuator_force_n, connection_stretch_m,
    actuator_healthy, halves + lateral_offset_m)."""
    out = _Writer(header_bytes)
    out.string(mode)
    out.strings(joint_names)
    out.doubles(estimate.position)
    out.doubles(estimate.velocity)
    out.bools(estimate.valid)
    out.strings(actuator_names)
    out.doubles(estimate.actuator_position)
    out.doubles(estimate.actuator_force_n)
    out.doubles(estimate.connection_stretch_m)
    out.bools(estimate.actuator_healthy)
    out.fixed_doubles(*estimate.halves, *estimate.lateral_offset_m)
    return out


def encode_joint_estimate(header_bytes: bytes, mode: str, joint_names: Sequence[str],
                          actuator_names: Sequence[str], estimate: JointOutput) -> bytes:
    """``JointEstimate`` as the joint_estimator node publishes it."""
    out = joint_estimate_writer(header_bytes, mode, joint_names, actuator_names, estimate)
    out.string(estimate.status_message)
    return out.finish()


def string_suffix(text: str, offset: int) -> bytes:
    """A CDR string field's bytes when written ``offset`` bytes into a message (alignment padding first)."""
    out = _Writer(b"")
    out.buf += bytes(offset - 4)
    out.string(text)
    return bytes(out.buf[offset:])
