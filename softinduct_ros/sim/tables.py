"""Uniform-grid lookup tables, built once at construction and interpolated per step (O(1))."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.sim.errors import SimConfigError

__all__ = ["UniformTable"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class UniformTable:
    """Piecewise-linear tables of several quantities for several rows on one uniform grid.

    Attributes:
        start: first grid point.
        step: grid spacing (> 0).
        values: ``(n_quantities, n_rows, n_points)``; row ``i`` is evaluated at input ``x[i]``.
    """

    start: float
    step: float
    values: FloatArray

    @classmethod
    def from_grid(cls, grid: ArrayLike, values: ArrayLike) -> UniformTable:
        """Build from an evenly spaced ``grid`` (``n_points``) and matching ``values``."""
        points = np.asarray(grid, dtype=float)
        table = np.asarray(values, dtype=float)
        if points.ndim != 1 or points.size < 2 or table.shape[-1] != points.size or table.ndim != 3:
            raise SimConfigError(
                f"table values of shape {table.shape} do not match a grid of {points.size} points "
                "(expected (n_quantities, n_rows, n_points))"
            )
        steps = np.diff(points)
        if not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0) or steps[0] <= 0.0:
            raise SimConfigError("table grid must be increasing and evenly spaced")
        return cls(float(points[0]), float(steps[0]), table)

    def __post_init__(self) -> None:
        n_points = self.values.shape[-1]
        object.__setattr__(self, "_last", n_points - 1.000001)
        object.__setattr__(self, "_flat", self.values.reshape(self.values.shape[0], -1))
        object.__setattr__(self, "_row_offset", np.arange(self.values.shape[1]) * n_points)
        # Per row, the grid points as tuples of Python floats (one per quantity) for :meth:`row_at`.
        points = [list(zip(*self.values[:, row, :].tolist(), strict=True)) for row in range(self.values.shape[1])]
        object.__setattr__(self, "_points", points)

    @property
    def stop(self) -> float:
        """Last grid point."""
        return self.start + self.step * (self.values.shape[-1] - 1)

    def __call__(self, x: FloatArray) -> FloatArray:
        """Interpolate row ``i`` at ``x[i]`` (clamped to the grid): ``(n_quantities, n_rows)``."""
        position = np.minimum(np.maximum((x - self.start) / self.step, 0.0), self._last)
        index = position.astype(np.intp)
        flat = self._row_offset + index
        low = self._flat[:, flat]
        return low + (self._flat[:, flat + 1] - low) * (position - index)

    def row_at(self, row: int, x: float) -> tuple[float, ...]:
        """Scalar :meth:`__call__` of one row: every quantity of row ``row`` at ``x`` (clamped).

        The per-step path of the beds: the same operations on Python floats (identical results),
        without numpy's per-call overhead on 2-element arrays.
        """
        position = min(max((x - self.start) / self.step, 0.0), self._last)
        index = int(position)
        fraction = position - index
        low, high = self._points[row][index], self._points[row][index + 1]
        return tuple([a + (b - a) * fraction for a, b in zip(low, high, strict=True)])
