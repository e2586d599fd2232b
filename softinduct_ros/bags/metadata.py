"""rosbag2 ``metadata.yaml`` (version 9): build, write atomically, read back.

Layout (what ``ros2 bag`` Jazzy/Kilted and rosbags read)::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: N}
      starting_time: {nanoseconds_since_epoch: N}
      message_count: N
      topics_with_message_count:
        - topic_metadata: {name, type, serialization_format, offered_qos_profiles: [..],
                           type_description_hash}
          message_count: N
      compression_format: ''        # file/message compression only; MCAP chunk compression is
      compression_mode: ''          #   a storage setting, recorded here in custom_data
      relative_file_paths: [name_0.mcap, ...]
      files: [{path, starting_time, duration, message_count}, ...]
      custom_data: {softinduct.chunk_compression: zstd, ...}
      ros_distro: kilted

In version 9 ``offered_qos_profiles`` is a YAML list here, but a YAML string in each MCAP channel's
metadata; :func:`qos_profiles_list` converts the one into the other.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from softinduct_ros.bags.errors import BagReadError, BagWriteError
from softinduct_ros.bags.typestore import ROS_DISTRO

__all__ = [
    "METADATA_FILENAME",
    "METADATA_VERSION",
    "FileRecord",
    "TopicRecord",
    "build_metadata",
    "dump_metadata",
    "qos_profiles_list",
    "read_metadata",
    "write_metadata",
]

METADATA_FILENAME = "metadata.yaml"
METADATA_VERSION = 9
_ROOT_KEY = "rosbag2_bagfile_information"


class TopicRecord(NamedTuple):
    """What a bag stores about one topic (one MCAP channel)."""

    name: str
    msgtype: str
    serialization_format: str
    offered_qos_profiles: str
    type_description_hash: str


class FileRecord(NamedTuple):
    """Statistics of one storage file of a bag.

    Attributes:
        path: file name relative to the bag folder.
        start_ns: earliest log time in ns (0 when empty).
        end_ns: latest log time in ns (0 when empty).
        topic_counts: messages per topic name.
    """

    path: str
    start_ns: int
    end_ns: int
    topic_counts: Mapping[str, int]

    @property
    def message_count(self) -> int:
        """Total messages in the file."""
        return sum(self.topic_counts.values())


def qos_profiles_list(offered_qos_profiles: str) -> list[Any]:
    """Return the YAML string of QoS profiles as the list metadata version 9 stores ('' -> [])."""
    loaded = yaml.safe_load(offered_qos_profiles) if offered_qos_profiles.strip() else []
    return loaded if isinstance(loaded, list) else []


def _time_span(files: Sequence[FileRecord]) -> tuple[int, int]:
    """Return (start_ns, duration_ns) over the non-empty files, (0, 0) when all are empty."""
    used = [f for f in files if f.message_count]
    if not used:
        return 0, 0
    start = min(f.start_ns for f in used)
    return start, max(f.end_ns for f in used) - start


def _file_entry(record: FileRecord) -> dict[str, Any]:
    start, duration = _time_span([record])
    return {
        "path": record.path,
        "starting_time": {"nanoseconds_since_epoch": start},
        "duration": {"nanoseconds": duration},
        "message_count": record.message_count,
    }


def _topic_entry(topic: TopicRecord, count: int) -> dict[str, Any]:
    return {
        "topic_metadata": {
            "name": topic.name,
            "type": topic.msgtype,
            "serialization_format": topic.serialization_format,
            "offered_qos_profiles": qos_profiles_list(topic.offered_qos_profiles),
            "type_description_hash": topic.type_description_hash,
        },
        "message_count": count,
    }


def build_metadata(
    topics: Sequence[TopicRecord],
    files: Sequence[FileRecord],
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """Return the ``rosbag2_bagfile_information`` mapping (without the root key)."""
    start, duration = _time_span(files)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.message_count for f in files),
        "topics_with_message_count": [
            _topic_entry(t, sum(f.topic_counts.get(t.name, 0) for f in files)) for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [_file_entry(f) for f in files],
        "custom_data": dict(custom_data or {}),
        "ros_distro": ROS_DISTRO,
    }


def dump_metadata(information: Mapping[str, Any]) -> str:
    """Return ``information`` as YAML text (block style, key order kept)."""
    return yaml.safe_dump(dict(information), default_flow_style=False, sort_keys=False)


def write_metadata(bag_dir: Path, information: Mapping[str, Any]) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically (temp file, fsync, rename) and return its path.

    Raises:
        BagWriteError: the file cannot be written.
    """
    path = bag_dir / METADATA_FILENAME
    tmp = path.with_suffix(".yaml.tmp")
    try:
        with tmp.open("w", encoding="utf-8") as stream:
            stream.write(dump_metadata({_ROOT_KEY: dict(information)}))
            stream.flush()
            os.fsync(stream.fileno())
        tmp.replace(path)
    except OSError as err:
        msg = f"cannot write {path}: {err.strerror}; free disk space or fix the folder permissions"
        raise BagWriteError(msg, path=path, error_number=err.errno) from err
    return path


def read_metadata(bag_dir: Path) -> dict[str, Any] | None:
    """Return the ``rosbag2_bagfile_information`` mapping of ``bag_dir``, None if it has none.

    Raises:
        BagReadError: the file exists but is not rosbag2 metadata.
    """
    path = bag_dir / METADATA_FILENAME
    if not path.is_file():
        return None
    try:
        loaded = yaml.safe_load(path.read_text("utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        msg = f"{path}: not readable rosbag2 metadata ({type(err).__name__}); delete it and run "
        raise BagReadError(msg + "`softinduct bag recover` to rebuild it") from err
    if not isinstance(loaded, dict) or not isinstance(loaded.get(_ROOT_KEY), dict):
        msg = f"{path}: no '{_ROOT_KEY}' mapping; not a rosbag2 metadata file"
        raise BagReadError(msg)
    return loaded[_ROOT_KEY]
