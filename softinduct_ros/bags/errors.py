"""Errors of the bag layer (writing, reading, recovering rosbag2 MCAP bags)."""

from __future__ import annotations

from pathlib import Path

from softinduct_ros.errors import ConfigurationError, InputFileError, SoftinductError

__all__ = ["BagConfigError", "BagReadError", "BagWriteError"]


class BagConfigError(ConfigurationError):
    """A writer option, topic or message type is invalid (the message names it and the fix)."""


class BagReadError(InputFileError):
    """A bag or MCAP file is missing, truncated, corrupted or not a bag (the message names it)."""


class BagWriteError(SoftinductError, OSError):
    """Writing a bag file failed (disk full, unwritable folder, ...).

    Attributes ``errno``, ``strerror`` and ``filename`` are set as for any :class:`OSError`, so
    ``err.errno == errno.ENOSPC`` works. What was flushed before the error stays on disk and can
    be made readable with ``softinduct bag recover``.
    """

    def __init__(self, message: str, *, path: Path, error_number: int | None) -> None:
        super().__init__(message)
        self.errno = error_number
        self.strerror = message
        self.filename = str(path)

    def __str__(self) -> str:
        return str(self.strerror)
