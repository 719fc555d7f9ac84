"""Bounded logs of a simulated walk: preallocated arrays, one row every ``every`` ticks.

A 10 m crawl is ≈ 350,000 ticks at 1 kHz; keeping every tick of every channel as Python lists of
arrays took ≈ 1.3 GB. The metrics are measured at the full rate by :mod:`wbid.walk_metrics`, so
the logs only serve plots and post-processing: :func:`log_every` thins them to at most
``max_rows`` rows (every tick for walks up to ≈ 1.4 m at the default 50,000), ≈ 0.8 kB per row.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["WalkLog", "log_every", "MAX_ROWS"]

MAX_ROWS = 50_000


def log_every(n_ticks: int, max_rows: int = MAX_ROWS) -> int:
    """Decimation that keeps at most ``max_rows`` rows of ``n_ticks`` ticks."""
    if max_rows < 1:
        raise ValueError(f"max_rows must be >= 1, got {max_rows!r}")
    return max(1, math.ceil(n_ticks / max_rows))


class WalkLog:
    """Channels of shape ``(rows, *shape)``; :meth:`record` writes a row on every ``every``-th
    tick; :meth:`arrays` returns the rows written (numpy arrays, see
    :class:`wbid.walk_results.WalkResult` for the channels)."""

    def __init__(self, n_ticks: int, shapes: dict, every: int = 1):
        self.every = int(every)
        rows = max(1, math.ceil(max(n_ticks, 1) / self.every))
        self._data = {k: np.zeros((rows, *shape), dtype=dtype) for k, (shape, dtype) in shapes.items()}
        self.rows = 0

    def due(self, tick: int) -> bool:
        """Whether tick ``tick`` is logged."""
        return tick % self.every == 0

    def record(self, **row) -> None:
        if self.rows == len(next(iter(self._data.values()))):  # the walk outlasted its plan: grow
            self._data = {k: np.concatenate([a, np.zeros_like(a[: max(1, len(a) // 4)])])
                          for k, a in self._data.items()}
        for k, value in row.items():
            self._data[k][self.rows] = value
        self.rows += 1

    def arrays(self) -> dict:
        return {k: a[: self.rows] for k, a in self._data.items()}


def walk_log_shapes(n_feet: int, na: int) -> dict:
    """The channels of :func:`wbid.walk.run_walk`."""
    f, b, i = np.float64, np.bool_, np.int64
    return {
        "t": ((), f), "com": ((3,), f), "com_ref": ((3,), f), "com_vel": ((3,), f),
        "base_pos": ((3,), f), "base_height": ((), f), "base_rpy": ((3,), f),
        "feet": ((n_feet, 3), f), "foot_omega": ((n_feet, 3), f), "swing_ref": ((3,), f), "swing_refs": ((n_feet, 3), f),
        "swing_foot": ((), i), "stance": ((n_feet,), b), "load": ((n_feet,), f),
        "contact": ((n_feet,), b), "forces": ((n_feet, 3), f), "ctrl_forces": ((n_feet, 3), f),
        "tau": ((na,), f), "qp_ok": ((), b), "step_time": ((), f), "solve_time": ((), f),
    }
