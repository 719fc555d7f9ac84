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

    @property
    def planned_distance(self) -> float:
        """The planned advance (m): the step length over the plan's cycles."""
        return float(self.params.step_length * self.n_cycles)

    def planned_chord(self) -> np.ndarray:
        """The planned base displacement start → end (2, world)."""
        return self.pose(self.n_cycles)[0] - self.pose(0)[0]

    def touchdown_candidates(self, t: float) -> list:
        """The feet whose touchdown at ``t`` would be early but accepted: the stepping foot in
        the second half of its swing."""
        ph = self.phase_at(t)
        if ph.kind == "swing" and ph.foot is not None and t - ph.t0 > 0.5 * ph.duration:
            return [ph.foot]
        return []

    def touchdown_offset(self, foot: str, t: float) -> float:
        """A touchdown of the stepping ``foot`` at ``t`` against the plan (s): < 0 before its
        swing's planned end."""
        ph = self.phase_at(t)
        return t - ph.t0 - ph.duration

    def phase_at(self, t: float):
        """Phase active at ``t`` (clamped to the plan; boundaries belong to the later phase)."""
        return self._phases[self._phase_index(t)]

    def _phase_index(self, t: float) -> int:
        i = bisect.bisect_right(self._t0s, t) - 1
        return min(max(i, 0), len(self._phases) - 1)
