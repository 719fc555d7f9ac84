"""Contact states of the feet from the gait plan and the force each foot carries.

Never the simulator's contact flags: the inputs are the planner's stance set (what the gait
expects) and the normal forces estimated from the measured joint torques
(:class:`~wbid.estimation.leg_kinematics.LegKinematics`). A hysteresis on the force, with
thresholds that depend on the plan, decides: a planned-stance foot is believed in contact once it
carries ``stance_on`` of its nominal load and until it drops below ``stance_off`` (the unload
before lift-off); a planned-swing foot must carry ``swing_on`` (an early touchdown) so that the
swing leg's own inertia, which the quasi-static force estimate misses, is not a contact. A
planned lift-off (stance → swing in the plan) ends the contact at once: a trot lifts its feet
without unloading them first, and the swinging leg's inertia then kept the force above
``swing_off`` — the estimator held swinging feet still and drifted 0.15 m in 1 s.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Union

import numpy as np

from .params import ContactParams

__all__ = ["ContactEstimator", "stance_mask"]

StanceLike = Union[Mapping[str, bool], Iterable[str]]


def stance_mask(feet: tuple[str, ...], planned: StanceLike) -> np.ndarray:
    """Boolean array over ``feet`` from a dict {foot: in stance} or an iterable of stance feet
    (e.g. a :class:`~wbid.gait.GaitReference`'s ``stance`` set). Unknown names raise ValueError."""
    if isinstance(planned, Mapping):
        unknown = set(planned) - set(feet)
        if unknown:
            raise ValueError(f"planned stance names unknown feet {sorted(unknown)} (feet: {list(feet)})")
        return np.array([bool(planned.get(f, False)) for f in feet])
    names = set(planned)
    unknown = names - set(feet)
    if unknown:
        raise ValueError(f"planned stance names unknown feet {sorted(unknown)} (feet: {list(feet)})")
    return np.array([f in names for f in feet])


class ContactEstimator:
    """Per-foot contact state with force hysteresis.

    Args:
        feet: foot names (order of the force arrays).
        nominal_load: the per-foot share of the weight, m g / n_feet (N).
        params: thresholds (fractions of ``nominal_load``).
        initial: initial contact states (default: all feet in contact, a standing start).
    """

    def __init__(self, feet, nominal_load: float, params: ContactParams = ContactParams(),
                 initial=None):
        if not (np.isfinite(nominal_load) and nominal_load > 0):
            raise ValueError(f"nominal_load must be > 0 N, got {nominal_load!r}")
        self.feet = tuple(feet)
        self.params = params
        self.nominal_load = float(nominal_load)
        self.state = np.ones(len(self.feet), dtype=bool) if initial is None else np.array(initial, dtype=bool)
        self._planned = self.state.copy()  # the last plan's stance
        p, w = params, self.nominal_load
        self._on = np.array([p.swing_on * w, p.stance_on * w])    # index: planned stance (0/1)
        self._off = np.array([p.swing_off * w, p.stance_off * w])

    def reset(self, initial=None) -> None:
        self.state = np.ones(len(self.feet), dtype=bool) if initial is None else np.array(initial, dtype=bool)
        self._planned = self.state.copy()

    def update(self, normal_forces: np.ndarray, planned: StanceLike) -> np.ndarray:
        """New contact states (a copy) from the estimated normal forces (N, up positive) and
        the planned stance."""
        stance = stance_mask(self.feet, planned).astype(int)
        fn = np.asarray(normal_forces, dtype=float)
        fn = np.where(np.isfinite(fn), fn, 0.0)  # a bad estimate never makes a contact
        on, off = self._on[stance], self._off[stance]
        lifted = self._planned & (stance == 0)  # a planned lift-off: the contact ends now
        self._planned = stance.astype(bool)
        self.state = np.where(self.state & ~lifted, fn >= off, fn > on)
        return self.state.copy()
