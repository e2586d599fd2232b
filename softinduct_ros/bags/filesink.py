"""The bag files' output stream: an unbuffered, create-only file that fsyncs on demand.

Shared by :class:`~softinduct_ros.bags.chunkwriter.ChunkFileWriter` (every MCAP file we write) and
the bag writer's error messages.
"""

from __future__ import annotations

import os
from pathlib import Path

from softinduct_ros.bags.errors import BagWriteError

__all__ = ["DEFAULT_CHUNK_SIZE_BYTES", "FileSink", "write_error"]

#: Uncompressed size at which a chunk is closed even before the next flush.
DEFAULT_CHUNK_SIZE_BYTES = 1 << 20


def write_error(path: Path, err: OSError, action: str) -> BagWriteError:
    """Return a BagWriteError for ``err`` raised while ``action`` on ``path``."""
    msg = (
        f"cannot {action} {path}: {err.strerror or err} (errno {err.errno}); free disk space or "
        "fix the folder permissions; data flushed before this error can be rebuilt with "
        "`softinduct bag recover`"
    )
    return BagWriteError(msg, path=path, error_number=err.errno)


class FileSink:
    """Unbuffered, create-only output file that counts its bytes and fsyncs on demand.

    Every :class:`OSError` becomes a :class:`BagWriteError` naming the file and the errno.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.size_bytes = 0
        try:
            self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except OSError as err:
            raise write_error(path, err, "create") from err

    def write(self, data: bytes | memoryview) -> int:
        """Write all of ``data`` (looping over short writes); return its length."""
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as err:
            raise write_error(self.path, err, "write") from err
        self.size_bytes += len(data)
        return len(data)

    def tell(self) -> int:
        """Return the number of bytes written (the file offset)."""
        return self.size_bytes

    def fsync(self) -> None:
        """Force the written bytes to the storage device."""
        try:
            os.fsync(self._fd)
        except OSError as err:
            raise write_error(self.path, err, "fsync") from err

    def close(self) -> None:
        """Close the file descriptor (idempotent)."""
        fd, self._fd = self._fd, -1
        if fd >= 0:
            os.close(fd)
