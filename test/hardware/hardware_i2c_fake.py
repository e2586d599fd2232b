"""A fake Linux i2c-dev kernel interface below smbus2, for the DAC/ADC driver tests.

``os.open``/``os.close`` and ``ioctl`` are replaced; I2C_RDWR arguments are decoded from raw
memory with the kernel ABI (``struct i2c_rdwr_ioctl_data { struct i2c_msg *msgs; __u32 nmsgs; }``,
``struct i2c_msg { __u16 addr, flags, len; __u8 *buf; }``), so tests see the bytes on the wire.
A device is a callable ``respond(written: bytes, length: int) -> bytes`` answering read messages.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import os
from collections.abc import Callable

import pytest
import smbus2.smbus2 as smbus2_module
from i2c_rdwr import I2C_FUNCS, I2C_RDWR, rdwr_messages

FAKE_FD = 91

Responder = Callable[[bytes, int], bytes]


class FakeI2cKernel:
    """/dev/i2c-3 with one device; records every transaction; can fail with an errno."""

    def __init__(self, respond: Responder) -> None:
        self.respond = respond
        self.transactions: list[list[tuple[int, int, bytes]]] = []
        self.fail_errno: int | None = None
        self.open_errno: int | None = None

    def open(self, path: str, flags: int) -> int:
        if self.open_errno is not None:
            raise OSError(self.open_errno, os.strerror(self.open_errno))
        assert path == "/dev/i2c-3" and flags & os.O_RDWR
        return FAKE_FD

    def close(self, fd: int) -> None:
        assert fd == FAKE_FD

    def ioctl(self, fd: int, request: int, arg: object) -> int:
        assert fd == FAKE_FD
        if request == I2C_FUNCS:
            arg.value = 1  # type: ignore[attr-defined]
        elif request == I2C_RDWR:
            self._rdwr(arg)
        else:
            raise OSError(errno.ENOTTY, "unexpected ioctl")
        return 0

    def _rdwr(self, arg: object) -> None:
        if self.fail_errno is not None:
            raise OSError(self.fail_errno, os.strerror(self.fail_errno))
        transaction, written = [], b""
        for msg in rdwr_messages(arg):
            if msg.is_read:
                ctypes.memmove(msg.buf, self.respond(written, msg.length), msg.length)
            else:
                written = msg.data()
            transaction.append((msg.addr, msg.flags, msg.data()))
        self.transactions.append(transaction)


def install(monkeypatch: pytest.MonkeyPatch, respond: Responder) -> FakeI2cKernel:
    """Route smbus2's kernel calls to a new fake."""
    fake = FakeI2cKernel(respond)
    monkeypatch.setattr(smbus2_module.os, "open", fake.open)
    monkeypatch.setattr(smbus2_module.os, "close", fake.close)
    monkeypatch.setattr(smbus2_module, "ioctl", fake.ioctl)
    monkeypatch.setattr(fcntl, "ioctl", fake.ioctl)
    return fake
