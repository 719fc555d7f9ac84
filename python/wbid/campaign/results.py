"""Survival boundaries of a campaign: per scenario and seed, then min / median / max.

The *boundary* of a seed is the hardest magnitude survived such that every easier magnitude
tried was survived too: a bisection's survived end, or, for fixed magnitudes, the hardest one
before the first failure (magnitudes sorted from easy to hard; a harder magnitude survived
after a failure is flagged ``monotone: false``). None: even the easiest failed. ``censored``
"above": the hardest magnitude tried was survived (the true boundary may be harder).
"""

from __future__ import annotations

import dataclasses
import statistics
from typing import Optional

__all__ = ["ScenarioResult", "SeedBoundary", "aggregate"]


@dataclasses.dataclass
class SeedBoundary:
    seed: int
    boundary: Optional[float]
    failed: Optional[float]  # easiest magnitude that failed (None: none failed)
    censored: Optional[str]
    monotone: bool
    cases: int
    errors: int


@dataclasses.dataclass
class ScenarioResult:
    name: str
    kind: str
    unit: str
    harder: str
    seeds: list  # SeedBoundary
    outcomes: list  # every CaseOutcome of the scenario, in spec order
    goal: Optional[float] = None

    def _key(self, b: Optional[float]) -> float:
        """Sort key from easiest (smallest) to hardest; None (nothing survived) first."""
        if b is None:
            return float("-inf")
        return b if self.harder == "up" else -b

    def _stat(self, which: str) -> Optional[float]:
        values = sorted((s.boundary for s in self.seeds), key=self._key)
        if which == "min":  # the least robust seed
            return values[0]
        if which == "max":
            return values[-1]
        mid = values[(len(values) - 1) // 2], values[len(values) // 2]
        if None in mid:
            return mid[0] if mid[0] == mid[1] else None
        return statistics.fmean(mid)

    @property
    def worst(self) -> Optional[float]:
        return self._stat("min")

    @property
    def median(self) -> Optional[float]:
        return self._stat("median")

    @property
    def best(self) -> Optional[float]:
        return self._stat("max")

    @property
    def n_cases(self) -> int:
        return len(self.outcomes)

    @property
    def errors(self) -> list:
        return [o for o in self.outcomes if o.error]

    @property
    def goal_met(self) -> Optional[bool]:
        """Every seed survives at least the goal (None: no goal)."""
        if self.goal is None:
            return None
        return all(s.boundary is not None and self._key(s.boundary) >= self._key(self.goal) for s in self.seeds)

    def to_dict(self) -> dict:
        return {
            "name": self.name, "kind": self.kind, "unit": self.unit, "harder": self.harder,
            "boundary_min": self.worst, "boundary_median": self.median, "boundary_max": self.best,
            "cases": self.n_cases, "errors": len(self.errors), "goal": self.goal, "goal_met": self.goal_met,
            "seeds": [dataclasses.asdict(s) for s in self.seeds],
        }


def _fixed_boundary(res: ScenarioResult, seed: int, outcomes: list) -> SeedBoundary:
    ordered = sorted(outcomes, key=lambda o: res._key(o.case.magnitude))
    boundary = failed = None
    monotone = True
    for o in ordered:
        if o.survived and failed is None:
            boundary = o.case.magnitude
        elif not o.survived and failed is None:
            failed = o.case.magnitude
        elif o.survived:
            monotone = False
    censored = "above" if failed is None else ("below" if boundary is None else None)
    return SeedBoundary(seed, boundary, failed, censored, monotone, len(outcomes),
                        sum(1 for o in outcomes if o.error))


def aggregate(spec, units: list, results: list) -> list[ScenarioResult]:
    """ScenarioResults (spec order) from the units and their results (same order)."""
    out = []
    for s in spec.scenarios:
        res = ScenarioResult(s.name, s.kind, s.unit, s.harder, [], [], s.goal)
        mine = [(u, r) for u, r in zip(units, results) if u.scenario == s.name]
        for seed in s.seeds:
            rs = [r for u, r in mine if u.seed == seed]
            outcomes = [o for r in rs for o in r.outcomes]
            res.outcomes += outcomes
            if s.bisect is not None:
                (r,) = rs
                monotone = all(o.survived == (res._key(o.case.magnitude) <= res._key(r.boundary))
                               for o in outcomes) if r.boundary is not None else True
                res.seeds.append(SeedBoundary(seed, r.boundary, r.failed, r.censored, monotone,
                                              len(outcomes), sum(1 for o in outcomes if o.error)))
            else:
                res.seeds.append(_fixed_boundary(res, seed, outcomes))
        out.append(res)
    return out
