"""Message types for bags: ROS 2 Kilted standard types plus the ``softinduct_msgs`` types.

A :class:`rosbags.typesys.store.Typestore` serializes and deserializes CDR without rclpy, and
generates the two things a self-describing rosbag2 MCAP file carries per type: the full message
definition in the ``ros2msg`` concatenated format (the main ``.msg`` text, then one
``MSG: pkg/Type`` section per nested type, separated by lines of 80 ``=``; what Foxglove,
``ros2 bag`` and ``mcap_ros2`` decode from), and the RIHS01 type-description hash that rosidl
computes for the same definition.

The ``softinduct_msgs`` ``.msg`` files are looked up, in order, in every ``AMENT_PREFIX_PATH``
prefix, the virtualenv prefix (both ``share/softinduct_msgs/msg``, what the running nodes were built
from) and finally the source tree next to this package.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import TypesysError
from rosbags.typesys.msg import normalize_msgtype
from rosbags.typesys.store import Typestore

from softinduct_ros.bags.errors import BagConfigError

__all__ = [
    "BASE_STORE",
    "CUSTOM_PACKAGE",
    "ROS_DISTRO",
    "build_typestore",
    "default_typestore",
    "find_msg_dir",
    "message_definition",
    "msgtype_name",
    "type_hash",
]

#: The rosbags store matching the ROS 2 distribution the project runs on.
BASE_STORE = Stores.ROS2_KILTED
#: ``ros_distro`` written into ``metadata.yaml``.
ROS_DISTRO = "kilted"
#: Our interface package.
CUSTOM_PACKAGE = "softinduct_msgs"

_SOURCE_MSG_DIR = Path(__file__).resolve().parents[2] / CUSTOM_PACKAGE / "msg"


def _candidate_msg_dirs() -> list[Path]:
    """Return the folders that may hold ``softinduct_msgs/*.msg``, most authoritative first."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    installed = [Path(prefix) / "share" / CUSTOM_PACKAGE / "msg" for prefix in prefixes]
    return [*installed, _SOURCE_MSG_DIR]


def find_msg_dir() -> Path:
    """Return the folder holding the ``softinduct_msgs`` ``.msg`` files.

    Raises:
        BagConfigError: no candidate folder holds any ``.msg`` file.
    """
    for folder in _candidate_msg_dirs():
        if any(folder.glob("*.msg")):
            return folder
    tried = ", ".join(str(p) for p in _candidate_msg_dirs())
    msg = (
        f"no {CUSTOM_PACKAGE} .msg files found (looked in {tried}); build the interface package "
        "(make msgs) or set AMENT_PREFIX_PATH to its install prefix"
    )
    raise BagConfigError(msg)


def msgtype_name(name: str) -> str:
    """Return the rosbag2 spelling ``pkg/msg/Type`` of ``pkg/Type`` or ``pkg/msg/Type``."""
    return normalize_msgtype(name)


def _types_from_dir(folder: Path) -> dict[str, object]:
    """Parse every ``<Type>.msg`` of ``folder`` as ``softinduct_msgs/msg/<Type>``."""
    types: dict[str, object] = {}
    for path in sorted(folder.glob("*.msg")):
        types.update(
            get_types_from_msg(path.read_text("utf-8"), f"{CUSTOM_PACKAGE}/msg/{path.stem}")
        )
    return types


def build_typestore(
    msg_dirs: Sequence[Path] | None = None, extra_definitions: Mapping[str, str] | None = None
) -> Typestore:
    """Return a new Kilted typestore with our custom types (and optional others) registered.

    Args:
        msg_dirs: folders of ``softinduct_msgs`` ``.msg`` files; default: :func:`find_msg_dir`.
        extra_definitions: ``{msgtype: ros2msg concatenated definition}`` of further types (for
            example the schemas of a bag recorded from other packages); types the store already
            knows are kept as they are.

    Raises:
        BagConfigError: a definition does not parse or conflicts with a known type.
    """
    store = get_typestore(BASE_STORE)
    try:
        for folder in msg_dirs if msg_dirs is not None else [find_msg_dir()]:
            store.register(_types_from_dir(Path(folder)))
        for msgtype, text in (extra_definitions or {}).items():
            if msgtype_name(msgtype) not in store.fielddefs:
                store.register(get_types_from_msg(text, msgtype_name(msgtype)))
    except TypesysError as err:
        msg = f"cannot register message definitions: {err}; fix the .msg text named there"
        raise BagConfigError(msg) from err
    return store


@lru_cache(maxsize=1)
def default_typestore() -> Typestore:
    """Return the shared typestore built by :func:`build_typestore` with default arguments."""
    return build_typestore()


def _known(msgtype: str, store: Typestore) -> str:
    """Return ``msgtype`` normalized, raising BagConfigError if ``store`` does not know it."""
    name = msgtype_name(msgtype)
    if name not in store.fielddefs:
        msg = (
            f"unknown message type {msgtype!r}: not a ROS 2 {ROS_DISTRO} standard type nor one of "
            f"{CUSTOM_PACKAGE}; check the spelling (pkg/msg/Type) or register it in the typestore"
        )
        raise BagConfigError(msg)
    return name


def message_definition(msgtype: str, store: Typestore | None = None) -> str:
    """Return the full ``ros2msg`` definition of ``msgtype`` (nested types appended as sections).

    Raises:
        BagConfigError: the type is unknown.
    """
    store = store or default_typestore()
    text, _ = store.generate_msgdef(_known(msgtype, store), ros_version=2)
    return text


def type_hash(msgtype: str, store: Typestore | None = None) -> str:
    """Return the ``RIHS01_<sha256>`` type-description hash of ``msgtype`` (as rosidl computes).

    Raises:
        BagConfigError: the type is unknown.
    """
    store = store or default_typestore()
    return store.hash_rihs01(_known(msgtype, store))
