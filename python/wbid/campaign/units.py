"""Units of work of a campaign, each one task for an executor.

A fixed-magnitude scenario gives one :class:`FixedUnit` per (seed, magnitude); a bisection one
:class:`BisectUnit` per seed, which runs its whole chain of cases in one task (each step depends
on the previous one; the chains of different scenarios and seeds run side by side, with no
barrier between bisection steps). :func:`run_unit` returns the outcomes in the order run.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Optional

from .bisection import bisect_boundary
from .cases import Case, CaseOutcome, run_case, safe_run_case

__all__ = ["FixedUnit", "BisectUnit", "UnitResult", "make_units", "run_unit"]


@dataclasses.dataclass(frozen=True)
class FixedUnit:
    scenario: str
    seed: int
    case: Case


@dataclasses.dataclass(frozen=True)
class BisectUnit:
    scenario: str
    seed: int
    case: Case  # magnitude 0: replaced at every step
    low: float
    high: float
    tolerance: float
    harder: str


@dataclasses.dataclass
class UnitResult:
    scenario: str
    seed: int
    outcomes: list  # CaseOutcome, in the order run
    boundary: Optional[float] = None  # bisections only
    failed: Optional[float] = None
    censored: Optional[str] = None


def make_units(spec) -> list:
    """The units of ``spec``, in spec order (scenario, seed, magnitude)."""
    units = []
    for s in spec.scenarios:
        for seed in s.seeds:
            base = Case(s.name, s.kind, dict(s.params), 0.0, seed, spec.robot, spec.distance,
                        spec.steps, dict(spec.gait), spec.survival, dict(spec.controller))
            if s.magnitudes is not None:
                units += [FixedUnit(s.name, seed, dataclasses.replace(base, magnitude=m)) for m in s.magnitudes]
            else:
                units.append(BisectUnit(s.name, seed, base, *s.bisect, s.harder))
    return units


def run_unit(unit, runner: Callable[[Case], CaseOutcome] = run_case) -> UnitResult:
    """Run one unit with ``runner`` (default: the simulation; a test injects its own)."""
    if isinstance(unit, FixedUnit):
        return UnitResult(unit.scenario, unit.seed, [safe_run_case(unit.case, runner)])
    outcomes: list[CaseOutcome] = []

    def survives(magnitude: float) -> bool:
        out = safe_run_case(dataclasses.replace(unit.case, magnitude=float(magnitude)), runner)
        outcomes.append(out)
        return out.survived

    b = bisect_boundary(survives, unit.low, unit.high, unit.tolerance, unit.harder)
    return UnitResult(unit.scenario, unit.seed, outcomes, b.boundary, b.failed, b.censored)
