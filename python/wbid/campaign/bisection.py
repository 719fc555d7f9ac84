"""Bisection of a survival boundary: the hardest magnitude a robot survives, within a tolerance.

Assumption (not checked beyond the two ends): survival is *monotone* in the magnitude — if the
robot survives a magnitude it survives every easier one. ``harder`` says which way is harder:
"up" (a larger push, payload, latency) or "down" (a lower friction, control rate, stiffness).

The hard end is tried first: if it is survived the boundary is at least that (censored
"above", one case). Otherwise the easy end is tried: if it fails too the boundary is below the
range (censored "below", ``boundary`` None). Otherwise the bracket [survived, failed] is halved
until it is at most ``tolerance`` wide; the boundary reported is its survived end (the hardest
magnitude actually survived, a conservative value). Cases: 2 + ceil(log2(range / tolerance)).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable, Optional

__all__ = ["BisectionResult", "bisect_boundary", "expected_cases"]


@dataclasses.dataclass
class BisectionResult:
    """boundary: hardest magnitude survived (None: not even the easy end); failed: easiest
    magnitude that failed (None: not even the hard end); censored: "above" (the hard end was
    survived), "below" (the easy end failed) or None; cases: (magnitude, survived) in the order
    they were run."""

    boundary: Optional[float]
    failed: Optional[float]
    censored: Optional[str]
    cases: list

    @property
    def n_cases(self) -> int:
        return len(self.cases)


def expected_cases(low: float, high: float, tolerance: float) -> int:
    """Cases of a bisection that brackets the boundary inside (low, high)."""
    return 2 + max(0, math.ceil(math.log2((high - low) / tolerance)))


def bisect_boundary(survives: Callable[[float], bool], low: float, high: float, tolerance: float,
                    harder: str = "up") -> BisectionResult:
    """Bisect ``survives(magnitude)`` over [low, high] (see the module docstring)."""
    if harder not in ("up", "down"):
        raise ValueError(f"harder must be 'up' or 'down', got {harder!r}")
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ValueError(f"bisection range must be finite with low < high, got [{low}, {high}]")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"bisection tolerance must be > 0, got {tolerance!r}")
    easy, hard = (low, high) if harder == "up" else (high, low)
    cases = []

    def run(x: float) -> bool:
        ok = bool(survives(x))
        cases.append((x, ok))
        return ok

    if run(hard):
        return BisectionResult(hard, None, "above", cases)
    if not run(easy):
        return BisectionResult(None, easy, "below", cases)
    while abs(hard - easy) > tolerance * (1 + 1e-9):
        mid = 0.5 * (easy + hard)
        if run(mid):
            easy = mid
        else:
            hard = mid
    return BisectionResult(easy, hard, None, cases)
