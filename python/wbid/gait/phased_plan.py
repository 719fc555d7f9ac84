"""What the gait planners share: a plan as a list of contiguous phases in time."""

from __future__ import annotations

import bisect

import numpy as np

__all__ = ["PhasedPlan"]


class PhasedPlan:
    """Base of :class:`~wbid.gait.CrawlPlanner` and :class:`~wbid.gait.BipedPlanner`: the
    phases ``_phases`` (each with ``t0``, ``t1``, ``footholds``) and their start times ``_t0s``,
    kept by the planner."""

    _phases: list
    _t0s: list

    @property
    def phases(self) -> list:
        """The planned phases (a copy of the list; contiguous in time)."""
        return list(self._phases)

    @property
    def duration(self) -> float:
        """End time of the plan [s]."""
        return self._phases[-1].t1

    @property
    def final_footholds(self) -> dict:
        """Footholds at the end of the plan."""
        return {n: np.array(f, dtype=float) for n, f in self._phases[-1].footholds.items()}

    def phase_at(self, t: float):
        """Phase active at ``t`` (clamped to the plan; boundaries belong to the later phase)."""
        return self._phases[self._phase_index(t)]

    def _phase_index(self, t: float) -> int:
        i = bisect.bisect_right(self._t0s, t) - 1
        return min(max(i, 0), len(self._phases) - 1)
