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
import struct
import sys
from collections.abc import Callable
from typing import Any

from rclpy.serialization import serialize_message

from softinduct_ros.nodes.msg_fields import ARRAY, PRIMITIVES, SEQUENCE, Unsupported, is_string, message_class

__all__ = ["serializer_for"]

_ENCAPSULATION = b"\x00\x01\x00\x00"


def serializer_for(msg_type: type) -> Callable[[Any], bytes]:
    """A function ``msg -> CDR bytes`` for messages of ``msg_type`` (equal to rclpy's ``serialize_message``)."""
    return _serializer(msg_type)


@functools.cache
def _serializer(msg_type: type) -> Callable[[Any], bytes]:
    if sys.byteorder != "little":
        return serialize_message
    try:
        writer = _writer(msg_type, aligned=True)
    except Unsupported:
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
def _writer(msg_type: type, aligned: bool = False) -> Callable[[bytearray, Any], None]:
    """Compile ``write(buf, m)`` appending the fields of ``msg_type`` (raises Unsupported).

    ``aligned``: ``buf`` holds the encapsulation only, so every offset is known until the first
    string or sequence; the writer of a message inside a sequence knows none."""
    code = _Code(aligned)
    code.message("m", msg_type)
    return code.compile()


class _Code:
    """The source of one writer. Nested messages are written inline; consecutive primitives at
    offsets known when the code is generated become one ``struct`` pack with their padding in it."""

    def __init__(self, aligned: bool) -> None:
        self.lines = ["def write(buf, m):"]
        self.namespace: dict[str, Any] = {"struct": struct, "_strings": _strings}
        self._format, self._values = "<", []  # the pending pack
        # what is known of len(buf) - 4 here: offset % modulus == residue (modulus 1: nothing)
        self.modulus, self.residue = (8, 0) if aligned else (1, 0)
        self._tags = 0

    def compile(self) -> Callable[[bytearray, Any], None]:
        self._flush()
        if len(self.lines) == 1:
            self.lines.append("    buf += b'\\x00'")  # an empty message is one (dummy) byte in CDR
        exec("\n".join(self.lines), self.namespace)  # noqa: S102 - source built from the message definition only
        return self.namespace["write"]

    def message(self, value: str, msg_type: type) -> None:
        for field, kind in msg_type.get_fields_and_field_types().items():
            self.field(f"{value}._{field}", kind)

    def field(self, value: str, kind: str) -> None:
        if kind in PRIMITIVES:
            self.primitive(*PRIMITIVES[kind], value)
        elif kind == "octet":
            self._flush()
            self._emit(f"if len({value}) != 1:", "    raise ValueError('octet')", f"buf += {value}")
            self._advanced(1)
        elif is_string(kind):
            raw = self._name("raw")
            self._emit(f"{raw} = {value}.encode()")
            self.primitive("I", 4, f"len({raw}) + 1")
            self._flush()
            self._emit(f"buf += {raw}", "buf += b'\\x00'")
            self.modulus, self.residue = 1, 0
        elif (sequence := SEQUENCE.match(kind)) is not None:
            self.elements(value, sequence["element"], None)
        elif (fixed := ARRAY.match(kind)) is not None:
            self.elements(value, fixed["element"], int(fixed["size"]))
        elif "/" in kind:
            self.message(value, message_class(kind))
        else:
            raise Unsupported(kind)

    def primitive(self, code: str, size: int, value: str) -> None:
        """Append one primitive to the pending pack, aligned to ``size``."""
        if size > self.modulus:  # the padding depends on what came before: pad at run time
            self._flush()
            self._pad(size)
            self.modulus, self.residue = size, 0
        pad = -self.residue % size
        self._format += "x" * pad + code
        self._values.append(value)
        self.residue = (self.residue + pad + size) % self.modulus

    def elements(self, value: str, element: str, size: int | None) -> None:
        """A sequence (``size`` None: with its uint32 count) or a fixed array of ``element``."""
        items = self._name("v")
        self._emit(f"{items} = {value}")
        if size is None:
            self.primitive("I", 4, f"len({items})")
        self._flush()
        if size is not None:
            self._emit(f"if len({items}) != {size}:", "    raise ValueError('array size')")
        if element in PRIMITIVES and element != "boolean":
            code, item = PRIMITIVES[element]
            if item > 1 and (item > self.modulus or -self.residue % item):
                self._emit(f"if len({items}):")  # (a fixed-size array is a numpy array)
                self._pad(item, indent="    ")
            pack = f"buf += struct.pack('<%d{code}' % len({items}), *{items})"
            if array.array(code).itemsize != item:  # array.array items are not the CDR element here
                self._emit(pack)
            else:  # rclpy keeps numeric sequences as array.array of this code: their bytes are the elements
                self._emit(f"if getattr({items}, 'typecode', None) == '{code}':", f"    buf += {items}.tobytes()",
                           "else:", f"    {pack}")
        elif element == "boolean":
            self._emit(f"buf += bytes(map(bool, {items}))")
        elif is_string(element):
            self._pad(4)  # nothing to do after the count
            self._emit(f"buf += _strings(tuple({items}))")
        elif "/" in element:
            writer = self._name("_W")
            self.namespace[writer] = _writer(message_class(element))
            self._emit(f"for item in {items}:", f"    {writer}(buf, item)")
        else:
            raise Unsupported(element)
        self.modulus, self.residue = 1, 0

    def _advanced(self, size: int) -> None:
        self.residue = (self.residue + size) % self.modulus

    def _pad(self, size: int, indent: str = "") -> None:
        """Padding of ``buf`` to ``size``, written now where the offset is known (the pending pack
        must be flushed)."""
        if size <= self.modulus:
            if -self.residue % size:
                self._emit(f"{indent}buf += bytes({-self.residue % size})")
        else:
            self._emit(f"{indent}pad = -(len(buf) - 4) % {size}", f"{indent}if pad:", f"{indent}    buf += bytes(pad)")

    def _flush(self) -> None:
        if self._format == "<":
            return
        packer = self._name("_S")
        self.namespace[packer] = struct.Struct(self._format)
        self._emit(f"buf += {packer}.pack({', '.join(self._values)})")
        self._format, self._values = "<", []

    def _emit(self, *lines: str) -> None:
        self.lines += [f"    {line}" for line in lines]

    def _name(self, prefix: str) -> str:
        self._tags += 1
        return f"{prefix}{self._tags}"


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
