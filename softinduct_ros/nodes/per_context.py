"""One object per rclpy context, made on request: how a process attaches its in-process bus
(:mod:`softinduct_ros.nodes.intra_process`) or its executor loops (:mod:`softinduct_ros.nodes.periodic`)
to the context its nodes are created on, so that the nodes find them without being told."""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

from rclpy.context import Context

__all__ = ["PerContext"]

T = TypeVar("T")


class PerContext(Generic[T]):
    """``T`` objects keyed by context (weakly: a shut-down context takes its object with it)."""

    def __init__(self, factory: Callable[[], T]) -> None:
        self._factory = factory
        self._objects: weakref.WeakKeyDictionary[Context, T] = weakref.WeakKeyDictionary()

    def enable(self, context: Context) -> T:
        """The object of ``context``, made on first use."""
        made = self._objects.get(context)
        if made is None:
            made = self._objects[context] = self._factory()
        return made

    def get(self, context: Context) -> T | None:
        """The object of ``context`` if one was enabled, else None."""
        return self._objects.get(context)
