"""Push recovery for a biped standing or in double support: a step towards the capture point.

The capture point ξ = c + ċ / ω (ω of the planner's cart-table) is where the CoM can still be
stopped; while it is inside the soles' support polygon the CoM task's PD stops the CoM by
itself. When a push puts it outside (:func:`wbid.gait.push_recovery.detect`, the crawl's
detector), :class:`BipedPushRecovery` makes the foot on the side ξ leaves through step, and
:meth:`wbid.gait.BipedPlanner.recover` re-plans from the measured CoM state: the ZMP onto the
other sole, the swing, the ZMP onto the new foothold, then between the feet. The foothold is
where ξ will be at touchdown with the ZMP on the stance sole, z + (ξ − z) e^{ωT}, its step
clipped to ``max_step`` and never closer to the stance foot sideways than the feet stood.
A foot already swinging keeps its plan (no reaction in single support).

Pure numpy: it sees only the arrays it is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .push_recovery import PushRecoveryParams, capture_point, detect

__all__ = ["BipedPushRecoveryParams", "BipedPushRecovery"]


@dataclass
class BipedPushRecoveryParams:
    """Thresholds and timings (m, s): ``capture_error`` and ``polygon_margin`` as the crawl's
    (:class:`~wbid.gait.push_recovery.PushRecoveryParams`); ``double_support`` moves the ZMP
    onto the stance sole before the lift-off, ``single_support`` is the recovery swing,
    ``max_step`` the longest step (m), ``cooldown`` no new reaction this soon after one."""

    capture_error: float = 0.05
    polygon_margin: float = 0.0
    large_error: float = 0.3
    double_support: float = 0.1
    single_support: float = 0.35
    max_step: float = 0.4
    cooldown: float = 0.5


class BipedPushRecovery:
    """Per-tick push detector and step planner of a :class:`wbid.gait.BipedPlanner`, with the
    interface of :class:`wbid.gait.push_recovery.PushRecovery` (:meth:`update`, :meth:`summary`)."""

    def __init__(self, planner, params: Optional[BipedPushRecoveryParams] = None):
        self.planner = planner
        self.params = params or BipedPushRecoveryParams()
        self.reactions: list[dict] = []
        self._last: Optional[float] = None
        self.xi_error_max = 0.0
        feet = list(planner.initial_feet.values())
        self._width = float(np.linalg.norm(feet[0][:2] - feet[1][:2]))  # the feet's spacing

    def update(self, t: float, ref, com, com_vel, feet: dict):
        """React at plan time ``t`` to the controller's CoM state; returns the re-planned
        reference or None."""
        p = self.params
        w = self.planner.omega
        xi = capture_point(com, com_vel, w)
        xi_ref = capture_point(ref.com_pos, ref.com_vel, w)
        self.xi_error_max = max(self.xi_error_max, float(np.linalg.norm(xi - xi_ref)))
        if ref.phase.kind == "swing" or t >= self.planner.duration:
            return None
        if self._last is not None and t - self._last < p.cooldown:
            return None
        reason = detect(xi, xi_ref, ref.support_polygon,
                        PushRecoveryParams(capture_error=p.capture_error, polygon_margin=p.polygon_margin,
                                           large_error=p.large_error))
        if reason is None:
            return None
        foot = self.stepping_foot(xi, ref)
        names = self.planner.foot_names
        z = np.asarray(ref.foot_targets[names[1] if foot == names[0] else names[0]], dtype=float)[:2]
        target = np.asarray(ref.foot_targets[foot], dtype=float).copy()
        # Along the heading, the pendulum on the stance sole until touchdown: ξ runs away from
        # it as e^(ω τ); across, the foot's own place moved by ξ's error outwards only (the
        # sideways divergence over the stance sole is the walk's own, which the plan's ZMP
        # transfer handles).
        c, s = math.cos(ref.heading), math.sin(ref.heading)
        R = np.array([[c, -s], [s, c]])
        ahead = R.T @ ((xi - z) * math.exp(w * (p.double_support + p.single_support)))
        err = R.T @ (xi - xi_ref)
        own = R.T @ (target[:2] - z)
        across = own[1] + (err[1] if err[1] * own[1] > 0 else 0.0)
        target[:2] = z + R @ np.array([ahead[0], across])
        target = self.clipped(target, foot, ref)
        self.planner.recover(t, com, com_vel, foot, target, p.double_support, p.single_support)
        self._last = float(t)
        self.reactions.append(dict(t=float(t), reason=reason, foot=foot,
                                   step=[float(x) for x in target[:2] - ref.foot_targets[foot][:2]],
                                   xi_error=float(np.linalg.norm(xi - xi_ref))))
        return self.planner.reference(t)

    def stepping_foot(self, xi, ref) -> str:
        """The foot on the side the capture point ``xi`` leaves through."""
        names = self.planner.foot_names
        mid = 0.5 * (ref.foot_targets[names[0]][:2] + ref.foot_targets[names[1]][:2])
        return max(names, key=lambda n: float((ref.foot_targets[n][:2] - mid) @ (np.asarray(xi)[:2] - mid)))

    def clipped(self, target, foot: str, ref) -> np.ndarray:
        """``target`` with the step from the foot's foothold at most ``max_step`` long and, across
        the stance foot, not closer to it than the feet stood (the legs would cross)."""
        names = self.planner.foot_names
        stance = names[1] if foot == names[0] else names[0]
        start = np.asarray(ref.foot_targets[foot], dtype=float)[:2]
        z = np.asarray(ref.foot_targets[stance], dtype=float)[:2]
        out = np.asarray(target, dtype=float).copy()
        move = out[:2] - start
        n = float(np.linalg.norm(move))
        if n > self.params.max_step:
            out[:2] = start + move * (self.params.max_step / n)
        side = (start - z) / max(float(np.linalg.norm(start - z)), 1e-9)
        across = float((out[:2] - z) @ side)
        if across < self._width:
            out[:2] += (self._width - across) * side
        return out

    def summary(self) -> dict:
        """``push_reactions``, ``push_steps`` (both: one step per reaction), ``push_step_shift_max``
        (the longest recovery step, m), ``push_reaction_times``, ``push_xi_error_max`` (m)."""
        steps = [float(np.linalg.norm(r["step"])) for r in self.reactions]
        return {
            "push_reactions": len(self.reactions),
            "push_steps": len(self.reactions),
            "push_step_shift_max": max(steps, default=0.0),
            "push_reaction_times": [r["t"] for r in self.reactions],
            "push_xi_error_max": self.xi_error_max,
        }
