"""Message objects built without the generated constructors' per-field overhead.

A rosidl-generated constructor evaluates the default of every field, the ones it is given too
(``kwargs.get('header', Header())`` builds a Header and its Time to throw away), then assigns each
field through its property setter, which converts numeric sequences to ``array.array`` a second
time. An ``InductanceArray`` with its Header took 20 us here, more than any node's own work on a
scan (docs/performance.md, run AA). :func:`builder_for` compiles, once per message type, a
function taking the same keyword arguments that fills the message's slots directly, with what the
setters would store: numeric sequences as a new ``array.array`` of the field's type code, every
other value as given; an omitted field gets a fresh default (the generated constructor's value).
Field values are not checked (rclpy does not check them either unless ``ROS_PYTHON_CHECK_FIELDS=1``);
a wrong value is refused when the message is published or serialised, as before.

A type with a field the generator does not handle (fixed-size arrays, which rosidl keeps as numpy
arrays) gets its generated constructor, so :func:`builder_for` serves every type; so does every
type while ``ROS_PYTHON_CHECK_FIELDS=1`` asks the generated code to check each field.
"""

from __future__ import annotations

import array
import functools
import keyword
from collections.abc import Callable
from typing import Any

from softinduct_ros.nodes.msg_fields import PRIMITIVES, SEQUENCE, Unsupported, is_string, message_class

__all__ = ["builder_for"]

_IMMUTABLE = (bool, int, float, str, bytes)


def builder_for(msg_type: type) -> Callable[..., Any]:
    """``build(**fields)`` returning a new ``msg_type``, equal to ``msg_type(**fields)`` (module docstring)."""
    try:
        return _builder(msg_type)
    except Unsupported:
        return msg_type


@functools.cache
def _builder(msg_type: type) -> Callable[..., Any]:
    template = msg_type()  # the generated constructor's defaults
    if getattr(template, "_check_fields", False):
        raise Unsupported("ROS_PYTHON_CHECK_FIELDS=1: the generated constructor checks the fields")
    # every name of the generated code but the fields starts with "_", which a ROS field name cannot
    namespace: dict[str, Any] = {"_new": object.__new__, "_cls": msg_type, "_array": array.array, "_list": list,
                                 "_M": _MISSING}
    fields = msg_type.get_fields_and_field_types()
    if any(keyword.iskeyword(name) for name in fields):
        raise Unsupported("a field named like a Python keyword")
    keywords = "".join(f", {name}=_M" for name in fields)
    lines = [f"def build({'*' + keywords if fields else ''}):", "    _m = _new(_cls)"]
    if "_check_fields" in getattr(msg_type, "__slots__", ()):
        lines.append("    _m._check_fields = False")
    for index, (name, kind) in enumerate(fields.items()):
        given, default = _field_code(name, kind, getattr(template, f"_{name}"), f"f{index}", namespace)
        lines += [f"    if {name} is _M:", f"        _m._{name} = {default}", "    else:",
                  f"        _m._{name} = {given}"]
    lines.append("    return _m")
    exec("\n".join(lines), namespace)  # noqa: S102 - source built from the message definition only
    build = namespace["build"]
    build.__doc__ = f"A new {msg_type.__name__} (softinduct_ros.nodes.msg_builder)."
    return build


class _Missing:
    """The default of an omitted keyword argument."""


_MISSING = _Missing()


def _field_code(name: str, kind: str, default: Any, tag: str, namespace: dict[str, Any]) -> tuple[str, str]:
    """(expression storing the given ``name``, expression of a fresh default) for one field."""
    sequence = SEQUENCE.match(kind)
    if kind in PRIMITIVES or is_string(kind) or kind in ("octet", "char", "wstring"):
        if not isinstance(default, _IMMUTABLE):
            raise Unsupported(kind)
        namespace[f"_D_{tag}"] = default
        return name, f"_D_{tag}"
    if sequence is not None:
        element = sequence["element"]
        if isinstance(default, array.array):  # numeric elements: the setter stores a new array of this code
            if element not in PRIMITIVES or default.typecode != PRIMITIVES[element][0]:
                raise Unsupported(kind)
            namespace[f"_D_{tag}"] = default.tolist()
            return f"_array({default.typecode!r}, {name})", f"_array({default.typecode!r}, _D_{tag})"
        if not isinstance(default, list) or not all(isinstance(v, _IMMUTABLE) for v in default):
            raise Unsupported(kind)
        namespace[f"_D_{tag}"] = tuple(default)
        return name, f"_list(_D_{tag})"
    if "/" in kind:
        namespace[f"_B_{tag}"] = _builder(message_class(kind))
        return name, f"_B_{tag}()"
    raise Unsupported(kind)  # fixed-size arrays (numpy) and anything newer
