"""Periodic gaits as data (trot, pace, bound, ...) and their contact schedule (pure numpy): the
first piece of the dynamic-gait stack (issue 13: a trot under a convex MPC).

A gait is a period T, a duty factor d (the stance fraction of each foot's cycle) and a phase
offset per leg: foot f is in stance while its phase φ_f(t) = frac(t / T + offset_f) < d, then
swings for (1 − d) T. Legs are named by their place on the body — "LF", "RF", "LH", "RH" (left /
right, front / hind) — so one gait serves every quadruped; :func:`leg_names` finds which foot
frame is which from the feet's positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
import numpy as np

__all__ = ["LEGS", "Gait", "GAITS", "GaitSchedule", "leg_names"]

LEGS = ("LF", "RF", "LH", "RH")


@dataclass(frozen=True)
class Gait:
    """A periodic gait: ``period`` (s, > 0), ``duty`` (stance fraction of each foot's cycle, in
    (0, 1]; 1 stands) and ``offsets`` (phase offset in [0, 1) of each leg of :data:`LEGS`)."""

    name: str
    period: float
    duty: float
    offsets: dict = field(default_factory=dict)

    def __post_init__(self):
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"gait {self.name!r}: period must be > 0 s, got {self.period!r}")
        if not (0.0 < self.duty <= 1.0):
            raise ValueError(f"gait {self.name!r}: duty must be in (0, 1], got {self.duty!r}")
        missing = [leg for leg in LEGS if leg not in self.offsets]
        if missing:
            raise ValueError(f"gait {self.name!r}: no phase offset for legs {missing}")
        bad = {k: v for k, v in self.offsets.items() if not 0.0 <= v < 1.0}
        if bad:
            raise ValueError(f"gait {self.name!r}: offsets must be in [0, 1), got {bad}")

    @property
    def stance_duration(self) -> float:
        return self.duty * self.period

    @property
    def swing_duration(self) -> float:
        return (1.0 - self.duty) * self.period


#: The usual quadruped gaits: diagonal pairs (trot), lateral pairs (pace), front / hind pairs
#: (bound), all feet down (stand).
GAITS = {
    "trot": Gait("trot", 0.5, 0.5, {"LF": 0.0, "RH": 0.0, "RF": 0.5, "LH": 0.5}),
    "pace": Gait("pace", 0.5, 0.5, {"LF": 0.0, "LH": 0.0, "RF": 0.5, "RH": 0.5}),
    "bound": Gait("bound", 0.4, 0.5, {"LF": 0.0, "RF": 0.0, "LH": 0.5, "RH": 0.5}),
    "stand": Gait("stand", 1.0, 1.0, {"LF": 0.0, "RF": 0.0, "LH": 0.0, "RH": 0.0}),
}


def leg_names(feet: dict) -> dict:
    """{foot frame: leg name} from the feet's positions (3, world, the robot facing +x): the two
    feet ahead of the others' mean are the front ones, of each pair the one with the larger y
    the left one. Raises ValueError unless there are four feet."""
    if len(feet) != 4:
        raise ValueError(f"a quadruped gait needs four feet, got {len(feet)}")
    names = sorted(feet, key=lambda f: -float(feet[f][0]))
    front, hind = names[:2], names[2:]
    out = {}
    for pair, end in ((front, "F"), (hind, "H")):
        left, right = sorted(pair, key=lambda f: -float(feet[f][1]))
        out[left], out[right] = "L" + end, "R" + end
    return out


class GaitSchedule:
    """The contact schedule of a :class:`Gait` for the feet ``legs`` ({foot frame: leg name}),
    starting at time ``t0`` (phase 0 of the gait)."""

    def __init__(self, gait: Gait, legs: dict, t0: float = 0.0):
        unknown = {f: leg for f, leg in legs.items() if leg not in LEGS}
        if unknown:
            raise ValueError(f"unknown leg names {unknown} (legs are {LEGS})")
        self.gait = gait
        self.legs = dict(legs)
        self.feet: tuple = tuple(legs)
        self.t0 = float(t0)

    def phase(self, foot: str, t: float) -> float:
        """φ_f(t) in [0, 1): stance while < duty."""
        g = self.gait
        x = (float(t) - self.t0) / g.period + g.offsets[self.legs[foot]]
        return x - math.floor(x)

    def in_stance(self, foot: str, t: float) -> bool:
        return self.phase(foot, t) < self.gait.duty

    def stance(self, t: float) -> set:
        """The feet in stance at ``t``."""
        return {f for f in self.feet if self.in_stance(f, t)}

    def swing_progress(self, foot: str, t: float) -> float:
        """How far through its swing ``foot`` is at ``t`` (0 at lift-off, 1 at touchdown); 0
        in stance."""
        g = self.gait
        phi = self.phase(foot, t)
        return 0.0 if phi < g.duty else (phi - g.duty) / (1.0 - g.duty)

    def time_to_touchdown(self, foot: str, t: float) -> float:
        """Time until ``foot``'s next touchdown (phase 0; a full period away in stance at phase 0)."""
        return (1.0 - self.phase(foot, t)) * self.gait.period

    def time_to_lift_off(self, foot: str, t: float) -> float:
        """Time until ``foot`` next lifts off (inf for a gait that never swings)."""
        g = self.gait
        if g.duty >= 1.0:
            return math.inf
        phi = self.phase(foot, t)
        return ((g.duty - phi) if phi < g.duty else (1.0 + g.duty - phi)) * g.period

    def contact_table(self, t: float, dt: float, n: int) -> np.ndarray:
        """(n, feet) booleans: which feet are in stance at ``t + k dt``, k = 0 .. n − 1 (an
        MPC's contact schedule over its horizon)."""
        return np.array([[self.in_stance(f, t + k * dt) for f in self.feet] for k in range(int(n))], dtype=bool)

