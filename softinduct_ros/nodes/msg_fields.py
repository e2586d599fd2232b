"""The ROS 2 field type strings of a Python message class (``get_fields_and_field_types()``), as
the generated-code modules :mod:`~softinduct_ros.nodes.msg_encoder` and
:mod:`~softinduct_ros.nodes.msg_builder` read them."""

from __future__ import annotations

import importlib
import re

__all__ = ["ARRAY", "BOUNDED_STRING", "PRIMITIVES", "SEQUENCE", "Unsupported", "is_string", "message_class"]

#: primitive type -> (struct and array.array code, size); the size is also the CDR alignment.
PRIMITIVES: dict[str, tuple[str, int]] = {
    "boolean": ("?", 1), "int8": ("b", 1), "uint8": ("B", 1), "int16": ("h", 2), "uint16": ("H", 2),
    "int32": ("i", 4), "uint32": ("I", 4), "int64": ("q", 8), "uint64": ("Q", 8),
    "float": ("f", 4), "double": ("d", 8),
}
#: ``sequence<T>`` or ``sequence<T, N>`` (bounded)
SEQUENCE = re.compile(r"^sequence<(?P<element>[^,>]+)(?:, ?\d+)?>$")
#: ``T[N]`` (fixed size)
ARRAY = re.compile(r"^(?P<element>[^\[]+)\[(?P<size>\d+)\]$")
BOUNDED_STRING = re.compile(r"^string<=\d+$")


class Unsupported(Exception):
    """A field type a code generator does not handle (the caller falls back to rclpy's own code)."""


def is_string(kind: str) -> bool:
    """``string`` or a bounded ``string<=N``."""
    return kind == "string" or BOUNDED_STRING.match(kind) is not None


def message_class(kind: str) -> type:
    """``pkg/Name`` or ``pkg/msg/Name`` -> the Python class (raises Unsupported if not importable)."""
    parts = kind.split("/")
    package, name = parts[0], parts[-1]
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError) as err:
        raise Unsupported(kind) from err
