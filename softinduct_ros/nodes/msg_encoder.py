"""CDR bytes of a ROS 2 Python message object, from code generated per message type.

``rclpy.serialization.serialize_message`` converts the whole Python message into its C struct
before serialising it; in the composed graph that was the largest single cost of recording
in-process (:mod:`softinduct_ros.nodes.intra_process`) (17 us median per message inside the loaded 1 kHz process, 8 us alone). For the
types the graph records, :func:`serializer_for` writes the bytes straight from the message's
slots with Python source generated once per type (the approach of rosbags' serializer), in
the little-endian XCDR1 layout every ROS 2 rmw writes (:mod:`softinduct_ros.bags.cdr` gives the
rules): the 4-byte encapsulation ``00 01 00 00``, then the fields in ``.msg`` order, each
primitive aligned to its size relative to the end of the encapsulation; strings as a uint32
length including the NUL; sequences as a uint32 count, then the elements.

Supported field types: the numeric primitives, ``boolean``, ``octet``, ``string`` (bounded
too), nested messages, and sequences and fixed arrays of those. For any other type (``wstring``,
``char``, byte sequences) :func:`serializer_for` returns rclpy's ``serialize_message``, so every
type serialises. A value the generated code cannot pack (out of range, wrong type) falls back
to rclpy's serialiser too, which raises the error DDS would.
"""

from __future__ import annotations

import array
import functools
import importlib
import re
import struct
import sys
from collections.abc import Callable
from typing import Any

from rclpy.serialization import serialize_message

__all__ = ["serializer_for"]

_ENCAPSULATION = b"\x00\x01\x00\x00"
#: primitive type -> (struct code, size); the size is also the alignment.
_PRIMITIVES: dict[str, tuple[str, int]] = {
    "boolean": ("?", 1), "int8": ("b", 1), "uint8": ("B", 1), "int16": ("h", 2), "uint16": ("H", 2),
    "int32": ("i", 4), "uint32": ("I", 4), "int64": ("q", 8), "uint64": ("Q", 8),
    "float": ("f", 4), "double": ("d", 8),
}
_SEQUENCE = re.compile(r"^sequence<(?P<element>[^,>]+)(?:, ?\d+)?>$")
_ARRAY = re.compile(r"^(?P<element>[^\[]+)\[(?P<size>\d+)\]$")
_BOUNDED_STRING = re.compile(r"^string<=\d+$")


class _Unsupported(Exception):
    """A field type the generator does not handle (rclpy serialises the message instead)."""


def serializer_for(msg_type: type) -> Callable[[Any], bytes]:
    """A function ``msg -> CDR bytes`` for messages of ``msg_type`` (equal to rclpy's ``serialize_message``)."""
    return _serializer(msg_type)


@functools.cache
def _serializer(msg_type: type) -> Callable[[Any], bytes]:
    if sys.byteorder != "little":
        return serialize_message
    try:
        writer = _writer(msg_type)
    except _Unsupported:
        return serialize_message

    def serialize(msg: Any) -> bytes:
        buf = bytearray(_ENCAPSULATION)
        try:
            writer(buf, msg)
        except (struct.error, TypeError, ValueError, AttributeError, OverflowError, UnicodeEncodeError):
            return serialize_message(msg)
        return bytes(buf)

    return serialize


@functools.cache
def _writer(msg_type: type) -> Callable[[bytearray, Any], None]:
    """Compile ``write(buf, msg)`` appending the fields of ``msg_type`` (raises _Unsupported)."""
    lines = ["def write(buf, m):"]
    namespace: dict[str, Any] = {"struct": struct, "_strings": _strings, "_U32": _U32}
    for index, (field, kind) in enumerate(msg_type.get_fields_and_field_types().items()):
        lines += _field_code(f"m._{field}", kind, f"f{index}", namespace)
    if len(lines) == 1:
        lines.append("    buf += b'\\x00'")  # an empty message is one (dummy) byte in CDR
    exec("\n".join(lines), namespace)  # noqa: S102 - source built from the message definition only
    return namespace["write"]


def _align(size: int) -> list[str]:
    if size == 1:
        return []
    return [f"    pad = -(len(buf) - 4) % {size}", "    if pad:", "        buf += bytes(pad)"]


def _field_code(value: str, kind: str, tag: str, namespace: dict[str, Any]) -> list[str]:
    """Source lines appending one field ``value`` of ROS type ``kind``."""
    if kind in _PRIMITIVES:
        code, size = _PRIMITIVES[kind]
        namespace[f"_S_{kind}"] = struct.Struct(f"<{code}")
        return [*_align(size), f"    buf += _S_{kind}.pack({value})"]
    if kind == "octet":
        return [f"    if len({value}) != 1:", "        raise ValueError('octet')", f"    buf += {value}"]
    if kind == "string" or _BOUNDED_STRING.match(kind):
        return [f"    raw = {value}.encode()", *_align(4), "    buf += _U32.pack(len(raw) + 1)", "    buf += raw",
                "    buf += b'\\x00'"]
    sequence, array = _SEQUENCE.match(kind), _ARRAY.match(kind)
    if sequence:
        return _elements_code(value, sequence["element"], None, tag, namespace)
    if array:
        return _elements_code(value, array["element"], int(array["size"]), tag, namespace)
    if "/" in kind:
        namespace[f"_W_{tag}"] = _writer(_message_class(kind))
        return [f"    _W_{tag}(buf, {value})"]
    raise _Unsupported(kind)


def _elements_code(value: str, element: str, size: int | None, tag: str, namespace: dict[str, Any]) -> list[str]:
    """A sequence (``size`` None: with its uint32 count) or a fixed array of ``element``."""
    lines = [f"    v = {value}"]
    if size is None:
        lines += [*_align(4), "    buf += _U32.pack(len(v))"]
    else:
        lines += [f"    if len(v) != {size}:", "        raise ValueError('array size')"]
    if element in _PRIMITIVES and element != "boolean":
        code, item = _PRIMITIVES[element]
        if item > 1:
            lines += ["    if len(v):", *["    " + line for line in _align(item)]]
        pack = f"buf += struct.pack('<%d{code}' % len(v), *v)"
        if array.array(code).itemsize != item:  # array.array items are not the CDR element here
            return [*lines, f"    {pack}"]
        # rclpy keeps numeric sequences as array.array of this code: their bytes are the elements
        return [*lines, f"    if getattr(v, 'typecode', None) == '{code}':", "        buf += v.tobytes()",
                "    else:", f"        {pack}"]
    if element == "boolean":
        return [*lines, "    buf += struct.pack('<%d?' % len(v), *v)"]
    if element == "string" or _BOUNDED_STRING.match(element):
        return [*lines, *_align(4), "    buf += _strings(tuple(v))"]
    if "/" in element:
        namespace[f"_W_{tag}"] = _writer(_message_class(element))
        return [*lines, "    for item in v:", f"        _W_{tag}(buf, item)"]
    raise _Unsupported(element)


_U32 = struct.Struct("<I")


@functools.lru_cache(maxsize=256)
def _strings(items: tuple[str, ...]) -> bytes:
    """The elements of a string sequence starting 4-byte aligned (the same bytes wherever it starts)."""
    out = bytearray()
    for index, item in enumerate(items):
        raw = item.encode()
        if index:
            out += bytes(-len(out) % 4)
        out += _U32.pack(len(raw) + 1) + raw + b"\x00"
    return bytes(out)


def _message_class(kind: str) -> type:
    """``pkg/Name`` or ``pkg/msg/Name`` -> the Python class (raises _Unsupported if not importable)."""
    parts = kind.split("/")
    package, name = parts[0], parts[-1]
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError) as err:
        raise _Unsupported(kind) from err
