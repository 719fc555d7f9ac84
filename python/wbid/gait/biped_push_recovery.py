"""Push recovery for a biped standing or in double support: a step towards the capture point.

The capture point ξ = c + ċ / ω (ω of the planner's cart-table) is where the CoM can still be
stopped; while it is inside the soles' support polygon the CoM task's PD stops the CoM by
itself. When a push puts it outside (:func:`wbid.gait.push_recovery.detect`, the crawl's
detector), :class:`BipedPushRecovery` makes the foot on the side ξ leaves through step, and
:meth:`wbid.gait.BipedPlanner.recover` re-plans from the measured CoM state: the ZMP onto the
other sole, the swing, the ZMP onto the new foothold, then between the feet. The foothold is the
foot's planned one moved by ξ's error: along the heading as the error will be at touchdown
(e^{ωT} of the linear pendulum), across as it is and outwards only; its step clipped to
``max_step`` and never closer to the stance foot sideways than the feet stood.
With ``in_swing``, a foot already swinging is re-aimed the same way and put down from where it
is, at its planned touchdown time (at least ``min_swing`` s away).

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
    ``max_step`` the longest step (m), ``min_swing`` the shortest time to put a swinging foot
    down, ``cooldown`` no new reaction this soon after one; ``in_swing``: react during a swing
    too (off: walking Talos, pushed at 30 % of a swing, then stood 250 N sideways instead of
    falling, but 300 N forward only by sliding 65 mm, a push it stands cleanly without)."""

    capture_error: float = 0.05
    polygon_margin: float = 0.0
    large_error: float = 0.3
    double_support: float = 0.1
    single_support: float = 0.35
    max_step: float = 0.4
    min_swing: float = 0.15
    cooldown: float = 0.5
    in_swing: bool = False


class BipedPushRecovery:
    """Per-tick push detector and step planner of a :class:`wbid.gait.BipedPlanner`, with the
    interface of :class:`wbid.gait.push_recovery.PushRecovery` (:meth:`update`, :meth:`summary`)."""

    def __init__(self, planner, params: Optional[BipedPushRecoveryParams] = None):
        self.planner = planner
        self.params = p = params or BipedPushRecoveryParams()
        self._detector = PushRecoveryParams(capture_error=p.capture_error, polygon_margin=p.polygon_margin,
                                            large_error=p.large_error)  # the crawl's detector's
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
        if t >= self.planner.duration or (self._last is not None and t - self._last < p.cooldown):
            return None
        reason = detect(xi, xi_ref, ref.support_polygon, self._detector)
        if reason is None:
            return None
        ph = ref.phase
        swinging = ph.kind == "swing"  # the swinging foot is re-aimed and put down
        if swinging and not p.in_swing:
            return None
        foot = ph.foot if swinging else self.stepping_foot(xi, ref)
        names = self.planner.foot_names
        z = np.asarray(ref.foot_targets[names[1] if foot == names[0] else names[0]], dtype=float)[:2]
        T = max(ph.t1 - t, p.min_swing) if swinging else p.double_support + p.single_support
        # Along the heading, the foot's planned place moved by ξ's error as it will be at
        # touchdown: with the ZMP where the plan has it, the error grows as e^(ω τ) (the linear
        # pendulum); across, moved by the error as it is, outwards only (the sideways
        # divergence over the stance sole is the walk's own, which the plan's ZMP transfer
        # handles).
        target = np.asarray(ref.foot_targets[foot], dtype=float).copy()
        c, s = math.cos(ref.heading), math.sin(ref.heading)
        R = np.array([[c, -s], [s, c]])
        err = R.T @ (xi - xi_ref)
        own = R.T @ (target[:2] - z)
        across = own[1] + (err[1] if err[1] * own[1] > 0 else 0.0)
        target[:2] = z + R @ np.array([own[0] + err[0] * math.exp(w * T), across])
        start = ph.footholds[foot] if swinging else ref.foot_targets[foot]
        target = self.clipped(target, start, z, ref.heading)
        if swinging:
            self.planner.recover(t, com, com_vel, foot, target, single_support=T, foot_position=feet[foot])
        else:
            self.planner.recover(t, com, com_vel, foot, target, p.double_support, p.single_support)
        self._last = float(t)
        self.reactions.append(dict(t=float(t), reason=reason, foot=foot, phase=ph.kind,
                                   step=[float(x) for x in target[:2] - np.asarray(start)[:2]],
                                   xi_error=float(np.linalg.norm(xi - xi_ref))))
        return self.planner.reference(t)

    def stepping_foot(self, xi, ref) -> str:
        """The foot on the side the capture point ``xi`` leaves through."""
        names = self.planner.foot_names
        mid = 0.5 * (ref.foot_targets[names[0]][:2] + ref.foot_targets[names[1]][:2])
        return max(names, key=lambda n: float((ref.foot_targets[n][:2] - mid) @ (np.asarray(xi)[:2] - mid)))

    def clipped(self, target, start, stance, heading: float) -> np.ndarray:
        """``target`` with the step from the foot's foothold ``start`` at most ``max_step`` long
        and, across the heading, not closer to the ``stance`` foot (xy) than the feet stood (the
        legs would cross)."""
        start = np.asarray(start, dtype=float)[:2]
        z = np.asarray(stance, dtype=float)[:2]
        out = np.asarray(target, dtype=float).copy()
        move = out[:2] - start
        n = float(np.linalg.norm(move))
        if n > self.params.max_step:
            out[:2] = start + move * (self.params.max_step / n)
        side = np.array([-math.sin(heading), math.cos(heading)])  # the heading's left
        if (start - z) @ side < 0:
            side = -side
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
