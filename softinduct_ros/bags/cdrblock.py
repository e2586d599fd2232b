"""Vectorised CDR of whole blocks: fixed-layout input messages decoded, output records encoded, with numpy.

Every ``/inductance`` scan of a recording normally has the same byte layout (same channel names,
same ``frame_id`` length), so N scans of L bytes are an (N, L) matrix whose columns hold the
fields at fixed offsets. :func:`decode_scan_rows` takes the layout of the first row from
:func:`~softinduct_ros.bags.cdr.scan_layout` (the per-message decoder's own cursor) and checks
that every other row has the same structure (all bytes except the stamp, the frame id's
characters and the value arrays equal to the first row's); otherwise it returns None and the
caller decodes message by message.

:class:`OutputRecords` encodes the three recomputed messages of N scans as MCAP message records:
the first scan's messages are encoded by :mod:`softinduct_ros.bags.cdr` (which records where each
value array lies), copied N times, and the headers and value columns overwritten, so the bytes
are the per-message encoder's by construction (tested). The ``JointEstimate`` status string,
the last field, is appended per distinct message.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.bags import cdr
from softinduct_ros.bags.chunks import MESSAGE_HEADER_BYTES
from softinduct_ros.estimation.batch import BlockOutput
from softinduct_ros.estimation.joint import JointOutput

__all__ = ["OutputRecords", "PressureRows", "ScanRows", "decode_pressure_rows", "decode_scan_rows", "f8_bytes"]

U8 = NDArray[np.uint8]


class ScanRows(NamedTuple):
    """N decoded scans of one layout: stamps (N,), headers (N, H) bytes, names, values (N, C)."""

    stamp_sec: NDArray[np.int64]
    stamp_nanosec: NDArray[np.int64]
    headers: U8
    channel_names: list[str]
    inductance_h: NDArray[np.float64]
    error_flags: NDArray[np.uint8]


class PressureRows(NamedTuple):
    """N decoded ``PressureArray`` messages of one layout: names and values (Pa, (N, K))."""

    names: list[str]
    pressure_pa: NDArray[np.float64]


def f8_bytes(values: NDArray) -> U8:
    """(N, K) float64 as its (N, 8K) little-endian bytes."""
    return np.ascontiguousarray(values, dtype="<f8").view(np.uint8).reshape(len(values), -1)


def _column(rows: U8, span: tuple[int, int], dtype: str) -> NDArray:
    offset, size = span
    return np.ascontiguousarray(rows[:, offset:offset + size]).view(dtype)


def _uniform(rows: U8, layout: cdr.Layout) -> bool:
    """Every row has the first row's structure (see module docstring)."""
    variable = np.zeros(rows.shape[1], bool)
    variable[4:12] = True  # stamp
    start, size = layout.frame_id
    variable[start:start + size] = True
    for offset, width in layout.spans:
        variable[offset:offset + width] = True
    fixed = rows[:, ~variable]
    return bool(np.all(fixed == fixed[0]))


def _shared_layout(rows: U8, layout_of: Callable[[bytes, str], cdr.Layout], topic: str) -> cdr.Layout | None:
    """The first row's layout if every row shares it (raises BagReadError if the first row is invalid)."""
    layout = layout_of(rows[0].tobytes(), topic)
    return layout if _uniform(rows, layout) else None


def decode_scan_rows(rows: U8, topic: str) -> ScanRows | None:
    """Decode N equal-length ``InductanceArray`` messages, (N, L) uint8; None unless all share a layout.

    Raises:
        BagReadError: the first row is not a valid message (names ``topic``).
    """
    layout = _shared_layout(rows, cdr.scan_layout, topic)
    if layout is None:
        return None
    _, _, inductance, flags, _ = layout.spans
    return ScanRows(_column(rows, (4, 4), "<i4").ravel().astype(np.int64),
                    _column(rows, (8, 4), "<u4").ravel().astype(np.int64), rows[:, 4:layout.header_end],
                    layout.names, _column(rows, inductance, "<f8"), _column(rows, flags, "u1"))


def decode_pressure_rows(rows: U8, topic: str) -> PressureRows | None:
    """Decode N equal-length ``PressureArray`` messages; None unless all share a layout.

    Raises:
        BagReadError: the first row is not a valid message (names ``topic``).
    """
    layout = _shared_layout(rows, cdr.pressures_layout, topic)
    return None if layout is None else PressureRows(layout.names, _column(rows, layout.spans[0], "<f8"))


def _record_head(channel_id: int, size: int) -> U8:
    """A message record's first 31 bytes (times zero, filled per row)."""
    head = np.zeros(MESSAGE_HEADER_BYTES, np.uint8)
    head[0] = 0x05
    head[1:9] = np.frombuffer((size + 22).to_bytes(8, "little"), np.uint8)
    head[9:11] = np.frombuffer(channel_id.to_bytes(2, "little"), np.uint8)
    return head


class _Part(NamedTuple):
    start: int  # of the payload within the row
    header: int  # bytes of the copied header
    spans: list[tuple[int, int]]


class OutputRecords:
    """The ``ActuatorLengthArray``, ``JointState`` and ``JointEstimate`` records of a run's scans.

    Args:
        channel_ids: channel of the lengths, joint states and joint estimate topics (the records' order).
        mode, joint_names, actuator_names, input_names: the fixed strings of the messages.
    """

    def __init__(self, channel_ids: Sequence[int], mode: str, joint_names: Sequence[str],
                 actuator_names: Sequence[str], input_names: Sequence[str]) -> None:
        self._channels = list(channel_ids)
        self._mode, self._joints = mode, list(joint_names)
        self._actuators, self._inputs = list(actuator_names), list(input_names)
        self._suffixes: dict[tuple[str, int], bytes] = {}

    def _writers(self, header: bytes, length_m: NDArray, valid: NDArray, out: JointOutput) -> list[cdr._Writer]:
        return [cdr.lengths_writer(header, self._actuators, length_m, valid),
                cdr.joint_state_writer(header, self._joints, out.position, out.velocity),
                cdr.joint_estimate_writer(header, self._mode, self._joints, self._inputs, out)]

    def _suffix(self, text: str, offset: int) -> bytes:
        key = (text, offset)
        if key not in self._suffixes:
            self._suffixes[key] = cdr.string_suffix(text, offset)
        return self._suffixes[key]

    def encode(self, headers: U8 | list[bytes], log_time_ns: NDArray[np.int64], length_m: NDArray,
               valid: NDArray, out: BlockOutput) -> tuple[U8, NDArray[np.int64], NDArray[np.uint16], NDArray[np.int64]]:
        """Records of N scans, three per scan in scan order: (records, offsets, channel ids, log times).

        ``headers`` is an (N, H) matrix (one layout) or a list of N header byte strings.
        """
        n = len(log_time_ns)
        texts = [out.messages[code] for code in out.status.tolist()]
        if isinstance(headers, list) or not n:
            return self._per_message(headers, log_time_ns, length_m, valid, out, texts)
        writers = self._writers(headers[0].tobytes(), length_m[0], valid[0], _row(out, 0))
        parts, payloads, at = [], [], 0
        for writer in writers:
            payload = bytes(writer.buf)
            parts.append(_Part(at + MESSAGE_HEADER_BYTES, headers.shape[1], writer.spans))
            payloads.append(payload)
            at += MESSAGE_HEADER_BYTES + len(payload)
        prefix = len(payloads[2])
        suffixes = [self._suffix(text, prefix) for text in out.messages]
        sizes = np.array([len(s) for s in suffixes])[out.status]
        template = np.concatenate([np.concatenate([_record_head(c, len(p)), np.frombuffer(p, np.uint8)])
                                   for c, p in zip(self._channels, payloads)])
        rows = np.tile(template, (n, 1))
        self._fill(rows, parts, headers, log_time_ns, length_m, valid, out)
        estimate_size = (prefix + 22 + sizes).astype("<u8")
        estimate_at = parts[2].start - MESSAGE_HEADER_BYTES
        rows[:, estimate_at + 1:estimate_at + 9] = estimate_size.view(np.uint8).reshape(n, 8)
        records, row_at = _append_suffixes(rows, suffixes, out.status, sizes)
        starts = np.array([part.start for part in parts]) - MESSAGE_HEADER_BYTES
        offsets = (row_at[:, None] + starts).ravel()
        return records, offsets, np.tile(np.array(self._channels, np.uint16), n), np.repeat(log_time_ns, 3)

    @staticmethod
    def _fill(rows: U8, parts: list[_Part], headers: U8, log_time_ns: NDArray[np.int64], length_m: NDArray,
              valid: NDArray, out: BlockOutput) -> None:
        times = log_time_ns.astype("<u8").view(np.uint8).reshape(-1, 8)
        columns = [[f8_bytes(length_m), f8_bytes(np.full_like(length_m, np.nan)), valid.view(np.uint8)],
                   [f8_bytes(out.position), f8_bytes(out.velocity)],
                   [f8_bytes(out.position), f8_bytes(out.velocity), out.valid.view(np.uint8),
                    f8_bytes(out.actuator_position), f8_bytes(out.actuator_force_n),
                    f8_bytes(out.connection_stretch_m), out.actuator_healthy.view(np.uint8),
                    f8_bytes(np.hstack([out.halves, out.lateral_offset_m]))]]
        for part, values in zip(parts, columns):
            record = part.start - MESSAGE_HEADER_BYTES
            rows[:, record + 15:record + 23] = times
            rows[:, record + 23:record + 31] = times
            rows[:, part.start + 4:part.start + 4 + part.header] = headers
            for (offset, size), value in zip(part.spans, values):
                rows[:, part.start + offset:part.start + offset + size] = value

    def _per_message(self, headers: list[bytes], log_time_ns: NDArray[np.int64], length_m: NDArray, valid: NDArray,
                     out: BlockOutput, texts: list[str]) -> tuple[U8, NDArray[np.int64], NDArray[np.uint16],
                                                                   NDArray[np.int64]]:
        """Scans of differing headers: each message by the per-message encoder."""
        chunks: list[bytes] = []
        offsets: list[int] = []
        at = 0
        for i, header in enumerate(headers):
            row = _row(out, i)._replace(status_message=texts[i])
            payloads = [cdr.encode_lengths(header, self._actuators, length_m[i], valid[i]),
                        cdr.encode_joint_state(header, self._joints, row.position, row.velocity),
                        cdr.encode_joint_estimate(header, self._mode, self._joints, self._inputs, row)]
            for channel, payload in zip(self._channels, payloads):
                head = _record_head(channel, len(payload))
                head[15:23] = head[23:31] = np.frombuffer(int(log_time_ns[i]).to_bytes(8, "little"), np.uint8)
                chunks += [head.tobytes(), payload]
                offsets.append(at)
                at += MESSAGE_HEADER_BYTES + len(payload)
        n = len(headers)
        return (np.frombuffer(b"".join(chunks), np.uint8), np.array(offsets, np.int64),
                np.tile(np.array(self._channels, np.uint16), n), np.repeat(log_time_ns, 3))


def _row(out: BlockOutput, i: int) -> JointOutput:
    halves = tuple(out.halves[i].tolist())
    offset = tuple(out.lateral_offset_m[i].tolist())
    return JointOutput(out.position[i], out.velocity[i], out.valid[i], out.actuator_position[i],
                       out.actuator_force_n[i], out.connection_stretch_m[i], out.actuator_healthy[i], halves, offset,
                       out.messages[int(out.status[i])])


def _append_suffixes(rows: U8, suffixes: list[bytes], status: NDArray[np.int32], sizes: NDArray
                     ) -> tuple[U8, NDArray[np.int64]]:
    """Each row followed by its status suffix, back to back; returns the bytes and each row's start."""
    width = rows.shape[1]
    if len(set(sizes.tolist())) <= 1:
        size = int(sizes[0]) if len(sizes) else 0
        table = np.array([np.frombuffer(s, np.uint8) for s in suffixes if len(s) == size]
                         if size else np.zeros((len(suffixes), 0), np.uint8))
        lookup = np.cumsum([len(s) == size for s in suffixes]) - 1
        full = np.hstack([rows, table[lookup[status]]]) if size else rows
        return full.ravel(), np.arange(len(rows), dtype=np.int64) * (width + size)
    pieces = [piece for row, code in zip(rows, status.tolist()) for piece in (row.tobytes(), suffixes[code])]
    starts = np.concatenate([[0], np.cumsum(width + sizes)[:-1]]).astype(np.int64)
    return np.frombuffer(b"".join(pieces), np.uint8), starts
