"""``ros2 bag info``-like summary of a bag, as a JSON-ready dict and as text."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from softinduct_ros.bags.reader import BagReader

__all__ = ["bag_info", "format_bag_info", "iso_time"]

_NS_PER_S = 1_000_000_000


def iso_time(time_ns: int) -> str:
    """Return ``time_ns`` (ns since the Unix epoch) as ISO 8601 UTC with nanoseconds."""
    seconds, nanoseconds = divmod(int(time_ns), _NS_PER_S)
    stamp = datetime.fromtimestamp(seconds, tz=UTC)
    return f"{stamp:%Y-%m-%dT%H:%M:%S}.{nanoseconds:09d}+00:00"


def topic_rate_hz(count: int, duration_ns: int) -> float:
    """Return the mean rate in Hz of ``count`` messages over a bag lasting ``duration_ns``.

    ``(count - 1) / duration``: for a topic spanning the bag at f Hz this is f. It is an average
    over the whole bag (per-topic first/last times are not in the MCAP summary); 0 if undefined.
    """
    if count < 2 or duration_ns <= 0:
        return 0.0
    return (count - 1) * _NS_PER_S / duration_ns


def bag_info(bag: Path | str) -> dict[str, Any]:
    """Return files, size, time span, counts and per-topic details of ``bag``.

    Keys: ``path``, ``storage_identifier``, ``ros_distro``, ``files`` (path, size_bytes,
    message_count, start_ns, end_ns, chunk_count, compression), ``size_bytes``, ``duration_s``,
    ``duration_ns``, ``start_ns``, ``end_ns``, ``start_iso``, ``end_iso``, ``message_count``,
    ``compression`` and ``topics`` (name, type, count, rate_hz, serialization_format,
    type_description_hash, offered_qos_profiles).

    Raises:
        BagReadError: the bag is missing, corrupted, truncated or not indexed.
    """
    with BagReader(bag) as reader:
        start_ns, end_ns = reader.start_ns, reader.end_ns
        duration_ns = end_ns - start_ns
        files = [{**f._asdict(), "path": str(f.path)} for f in reader.files]
        compressions = sorted({c for f in reader.files for c in f.compression.split(",")})
        return {
            "path": str(reader.path),
            "storage_identifier": "mcap",
            "ros_distro": (reader.metadata or {}).get("ros_distro", ""),
            "files": files,
            "size_bytes": sum(f.size_bytes for f in reader.files),
            "duration_s": duration_ns / _NS_PER_S,
            "duration_ns": duration_ns,
            "start_ns": start_ns,
            "end_ns": end_ns,
            "start_iso": iso_time(start_ns),
            "end_iso": iso_time(end_ns),
            "message_count": reader.message_count,
            "compression": ",".join(compressions),
            "topics": [
                {
                    "name": t.name,
                    "type": t.msgtype,
                    "count": t.message_count,
                    "rate_hz": topic_rate_hz(t.message_count, duration_ns),
                    "serialization_format": t.serialization_format,
                    "type_description_hash": t.type_description_hash,
                    "offered_qos_profiles": t.offered_qos_profiles,
                }
                for t in reader.topics.values()
            ],
        }


def _size_text(size_bytes: int) -> str:
    if size_bytes < 1024:
        return f"{size_bytes} B"
    size = size_bytes / 1024
    for unit in ("KiB", "MiB"):
        if size < 1024:
            return f"{size:.1f} {unit}"
        size /= 1024
    return f"{size:.1f} GiB"


def format_bag_info(info: dict[str, Any]) -> str:
    """Return :func:`bag_info`'s result as the text ``ros2 bag info`` prints."""
    lines = [
        f"Files:             {', '.join(Path(f['path']).name for f in info['files'])}",
        f"Bag size:          {_size_text(info['size_bytes'])}",
        f"Storage id:        {info['storage_identifier']}",
        f"ROS Distro:        {info['ros_distro'] or 'unknown'}",
        f"Duration:          {info['duration_s']:.9f} s",
        f"Start:             {info['start_iso']} ({info['start_ns']} ns)",
        f"End:               {info['end_iso']} ({info['end_ns']} ns)",
        f"Messages:          {info['message_count']}",
        f"Chunk compression: {info['compression']}",
        "Topic information:",
    ]
    lines += [
        f"  Topic: {t['name']} | Type: {t['type']} | Count: {t['count']} | "
        f"Rate: {t['rate_hz']:.3f} Hz | Serialization Format: {t['serialization_format']}"
        for t in info["topics"]
    ]
    return "\n".join(lines)
