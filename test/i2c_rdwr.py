"""Decoding the Linux I2C_RDWR ioctl argument, shared by the fake kernels below smbus2.

The tests replace ``fcntl.ioctl`` and read what smbus2 really hands the kernel: an
``i2c_rdwr_ioctl_data`` (messages pointer, count) pointing at ``i2c_msg`` structs (addr, flags,
len, buf pointer).
"""

from __future__ import annotations

import ctypes
import struct
from collections.abc import Iterator
from typing import NamedTuple

__all__ = ["I2C_FUNCS", "I2C_M_RD", "I2C_RDWR", "RdwrMessage", "rdwr_messages"]

I2C_FUNCS = 0x0705
I2C_RDWR = 0x0707
I2C_M_RD = 0x0001
_MSG = struct.Struct("@HHHP")
_RDWR = struct.Struct("@PI")


class RdwrMessage(NamedTuple):
    """One i2c_msg: address, flags, length and the address of its buffer."""

    addr: int
    flags: int
    length: int
    buf: int

    @property
    def is_read(self) -> bool:
        """True for a read message (I2C_M_RD)."""
        return bool(self.flags & I2C_M_RD)

    def data(self) -> bytes:
        """The buffer's bytes."""
        return ctypes.string_at(self.buf, self.length)


def rdwr_messages(arg: object) -> Iterator[RdwrMessage]:
    """The i2c_msg structs of an I2C_RDWR ioctl argument, in order."""
    raw = ctypes.string_at(ctypes.addressof(arg), ctypes.sizeof(arg))  # type: ignore[arg-type]
    msgs_ptr, nmsgs = _RDWR.unpack_from(raw)
    for i in range(nmsgs):
        yield RdwrMessage(*_MSG.unpack(ctypes.string_at(msgs_ptr + i * _MSG.size, _MSG.size)))
