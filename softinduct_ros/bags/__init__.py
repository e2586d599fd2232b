"""Bags: crash-safe rosbag2 MCAP writing, reading, recovery and info, without rclpy.

A bag is a folder with ``metadata.yaml`` (rosbag2 version 9) and ``<name>_<i>.mcap`` files in
the MCAP ``ros2`` profile, readable by ``ros2 bag``, Foxglove, rosbags and the mcap library.
"""

from softinduct_ros.bags.errors import BagConfigError, BagReadError, BagWriteError
from softinduct_ros.bags.info import bag_info, format_bag_info
from softinduct_ros.bags.reader import (
    BagFile,
    BagMessage,
    BagReader,
    TopicArrays,
    TopicInfo,
    read_topic_arrays,
)
from softinduct_ros.bags.recover import FileRecovery, RecoveryReport, recover_bag
from softinduct_ros.bags.typestore import (
    build_typestore,
    default_typestore,
    message_definition,
    type_hash,
)
from softinduct_ros.bags.writer import BagWriter

__all__ = [
    "BagConfigError",
    "BagFile",
    "BagMessage",
    "BagReadError",
    "BagReader",
    "BagWriteError",
    "BagWriter",
    "FileRecovery",
    "RecoveryReport",
    "TopicArrays",
    "TopicInfo",
    "bag_info",
    "build_typestore",
    "default_typestore",
    "format_bag_info",
    "message_definition",
    "read_topic_arrays",
    "recover_bag",
    "type_hash",
]
