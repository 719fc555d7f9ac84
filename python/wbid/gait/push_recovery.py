"""Push recovery for the crawl: detect a disturbance from the capture point, step and re-plan.

A push gives the CoM a velocity the quasi-static crawl never plans for. The linear inverted
pendulum (LIP) of height h says where the CoM can still be stopped: over the *capture point*
ξ = c + ċ / ω₀, ω₀ = √(g / h). When ξ leaves the support polygon, no contact force can stop the
CoM there (the robot tips over an edge), and the CoM task's PD, pulling back to the nominal
reference, only asks for forces the contacts cannot give. So :class:`PushRecovery`, once per
control tick:

* **detects**: ξ from the controller's state (not the simulator's) is outside the support
  polygon of the planned stance feet (by more than ``polygon_margin``) while more than
  ``capture_error`` from the reference's ξ_ref = c_ref + ċ_ref / ω₀, or farther than
  ``large_error`` from it anywhere (:func:`detect`). Inside the polygon the contact forces can
  stop the CoM, and the CoM task's PD does that better than a re-plan: reacting to every large
  error made a push away from the lifted foot, or forward, fall earlier (1025 N instead of
  1300 N, 888 N instead of 1162 N on the fast crawl);
* **steps**: a swinging foot is put down now (in ``touchdown_duration``), its foothold moved
  by the capture-point error ξ − ξ_ref predicted for the touchdown instant (ξ extrapolated at
  its measured rate: while the push lasts ξ keeps running away; :func:`predicted_capture_point`),
  outwards only sideways (stepping inwards would shrink the polygon and cross the legs;
  :func:`adjusted_foothold`); reactions during that step re-aim it;
* **re-plans** (:meth:`wbid.gait.CrawlPlanner.recover`): the CoM reference starts from the
  measured CoM and velocity and comes to rest at ξ (kept ``com_margin`` inside the new support
  polygon) in ``settle_factor / ω₀`` s, then the following steps are planned from there.

Not handled: a planned-stance foot the push lifts off the ground (the trunk tips over the
support diagonal) is still a contact for the controller, whose QP then pushes the airborne leg
around; most falls beyond the boundaries below end that way.

Measured (HyQ, fast crawl: swing / CoM shift 0.25 s, load / unload 0.05 s; 0.1 s push at the
first swing of the foot; boundary = largest force survived, bisection): towards the lifted left
hind foot at mid-swing 850 N without → 1231 N with (at 20 % of the swing 750 → 1162 N; the
right hind foot 1162 → 1300 N); away from it 1300 N and forward 1162 N, both unchanged (no
step helps there; the detector stays quiet); HyQ's default slow crawl, towards the left hind
foot, 750 → 1162 N. Undisturbed walks do not trigger it (|ξ − ξ_ref| ≤ 1.7 mm on 0.5 m).

Pure numpy, like the rest of :mod:`wbid.gait`: it sees only the arrays it is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .support import edge_distances, safe_com_target

__all__ = ["PushRecoveryParams", "PushRecovery", "omega0", "capture_point", "detect",
           "adjusted_foothold", "predicted_capture_point", "step_helps", "controller_state"]

GRAVITY = 9.81


@dataclass
class PushRecoveryParams:
    """Thresholds and timings of :class:`PushRecovery` (m, s).

    capture_error: |ξ − ξ_ref| above which ξ outside the support polygon triggers a reaction
        (an undisturbed HyQ crawl stays below 2 mm: ``push_xi_error_max`` 1.7 mm on 0.5 m).
    polygon_margin: how far outside the support polygon ξ must be.
    large_error: |ξ − ξ_ref| that triggers a reaction wherever ξ is.
    stance_replan: react with all feet down too (CoM re-plan only; no foot can step). Off: on
        the fast crawl it made forward pushes fall earlier; the CoM task's PD does better.
    max_step_adjust: largest foothold shift along and across the heading (reach of the leg).
    touchdown_duration: time to put a swinging foot down at its adjusted foothold (0.08 s
        caught more than 0.12 or 0.16 s on the fast crawl: the sooner the corner is back, the
        less the trunk tips over the diagonal).
    settle_factor: the re-planned CoM comes to rest in settle_factor / ω₀ s (2.5: a quintic
        starting at ċ that stops at ξ without overshoot).
    min_settle: shortest settle time.
    cooldown: no new reaction this soon after one (the new reference needs a few ticks to be
        tracked; a push still acting re-triggers after it).
    rate_window: ξ's rate (for :func:`predicted_capture_point`) is the finite difference over
        this window.
    """

    capture_error: float = 0.03
    polygon_margin: float = 0.0
    large_error: float = 0.25
    stance_replan: bool = False
    max_step_adjust: float = 0.15
    touchdown_duration: float = 0.08
    settle_factor: float = 2.5
    min_settle: float = 0.3
    cooldown: float = 0.05
    rate_window: float = 0.01


def omega0(com_height: float, gravity: float = GRAVITY) -> float:
    """LIP natural frequency √(g / h) (1/s) of a CoM ``com_height`` m above the ground."""
    if not com_height > 0.0:
        raise ValueError(f"CoM height above the feet must be > 0 m, got {com_height!r}")
    return math.sqrt(gravity / com_height)


def capture_point(com, com_vel, omega: float) -> np.ndarray:
    """Instantaneous capture point ξ = c + ċ / ω₀ (xy)."""
    return np.asarray(com, float)[:2] + np.asarray(com_vel, float)[:2] / omega


def detect(xi, xi_ref, polygon, params: PushRecoveryParams) -> Optional[str]:
    """Why the capture point ``xi`` calls for a reaction, or None: "outside_polygon" (more than
    ``params.polygon_margin`` outside the convex ``polygon`` and more than
    ``params.capture_error`` from ``xi_ref``) or "large_error" (more than
    ``params.large_error`` from ``xi_ref``)."""
    err = float(np.linalg.norm(np.asarray(xi, float)[:2] - np.asarray(xi_ref, float)[:2]))
    if err > params.large_error:
        return "large_error"
    if err > params.capture_error and len(polygon) >= 3:
        if float(np.min(edge_distances(xi, polygon))) < -params.polygon_margin:
            return "outside_polygon"
    return None


def predicted_capture_point(xi, xi_rate, time_ahead: float) -> np.ndarray:
    """ξ extrapolated ``time_ahead`` s at its measured rate ``xi_rate``: where it will be when
    the foot lands if the push keeps acting (it is unknown how long it lasts; the step
    adjustment's clip bounds a wrong guess)."""
    return np.asarray(xi, float)[:2] + max(time_ahead, 0.0) * np.asarray(xi_rate, float)[:2]


def adjusted_foothold(nominal, com, xi, xi_ref, heading: float, max_adjust: float) -> np.ndarray:
    """The swinging foot's foothold moved by the capture-point error ξ − ξ_ref, in the heading
    frame: along the heading as it is, across it only outwards (away from the CoM, on the
    foot's side), each component clipped to ``max_adjust``. Height: the nominal one."""
    c, s = math.cos(heading), math.sin(heading)
    R = np.array([[c, -s], [s, c]])
    err = R.T @ (np.asarray(xi, float)[:2] - np.asarray(xi_ref, float)[:2])
    side = R.T @ (np.asarray(nominal, float)[:2] - np.asarray(com, float)[:2])
    dx = float(np.clip(err[0], -max_adjust, max_adjust))
    dy = float(np.clip(err[1], -max_adjust, max_adjust)) if err[1] * side[1] > 0 else 0.0
    out = np.asarray(nominal, float).reshape(3).copy()
    out[:2] += R @ np.array([dx, dy])
    return out


def step_helps(xi, polygon, foothold, gain: float = 1e-3) -> bool:
    """True if putting a foot at ``foothold`` brings ``xi`` deeper inside (or less outside) the
    support polygon than ``polygon`` alone: the new corner replaces the edge ξ leaves through."""
    before = float(np.min(edge_distances(xi, polygon))) if len(polygon) >= 3 else -np.inf
    pts = np.vstack([np.asarray(polygon, float)[:, :2], np.asarray(foothold, float)[:2]])
    return float(np.min(edge_distances(xi, pts))) > before + gain


def controller_state(wc) -> tuple[np.ndarray, np.ndarray, dict]:
    """(CoM, CoM velocity, foot positions) as a :class:`wbid.walk.WalkController` sees them
    (its last update: the simulator's state or the estimator's, never MuJoCo's directly)."""
    st = wc.ctrl.state
    feet = {f: np.array(st.frame_position(i)) for f, i in wc.foot_ids.items()}
    return np.array(st.com), np.array(st.com_velocity), feet


class PushRecovery:
    """Per-tick push detector and re-planner of a :class:`wbid.gait.CrawlPlanner`.

    :meth:`update` returns the new reference when it re-planned (else None); ``reactions``
    lists what it did (time, reason, foot, foothold shift, CoM goal, ξ error; ``failed``: the
    re-plan's error when it could not re-plan, the plan then unchanged).
    """

    def __init__(self, planner, params: Optional[PushRecoveryParams] = None, gravity: float = GRAVITY):
        self.planner = planner
        self.params = params or PushRecoveryParams()
        self.gravity = float(gravity)
        self.reactions: list[dict] = []
        self._last: Optional[float] = None
        # step index -> (its planned foothold, the planned capture point) before the first
        # reaction of that step: later reactions of the step re-aim from there (not from the
        # last adjusted foothold, so the shifts do not pile up beyond max_step_adjust)
        self._anchor: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._history: list[tuple[float, np.ndarray]] = []  # (t, ξ) over rate_window
        self.xi_error_max = 0.0  # the largest |ξ − ξ_ref| seen (the detector's margin)

    def update(self, t: float, ref, com, com_vel, feet: dict):
        """React at plan time ``t`` to the state (``com``, ``com_vel``, foot positions ``feet``)
        given the planner's current reference ``ref``. Returns the re-planned reference or None."""
        p = self.params
        com, com_vel = np.asarray(com, float), np.asarray(com_vel, float)
        ground = np.mean([ref.foot_targets[f][2] for f in ref.stance]) if ref.stance else 0.0
        if not float(com[2]) - float(ground) > 0.05:  # the trunk is on the ground: no step helps
            return None
        w = omega0(float(com[2]) - float(ground), self.gravity)
        xi = capture_point(com, com_vel, w)
        self._history.append((float(t), xi))
        while len(self._history) > 2 and self._history[1][0] <= t - p.rate_window:
            self._history.pop(0)
        if t >= self.planner.duration or (self._last is not None and t - self._last < p.cooldown):
            return None
        xi_ref = capture_point(ref.com_pos, ref.com_vel, w)
        self.xi_error_max = max(self.xi_error_max, float(np.linalg.norm(xi - xi_ref)))
        reason = detect(xi, xi_ref, ref.support_polygon, p)
        if reason is None:
            return None
        ph = ref.phase
        footholds = {f: np.array(ref.foot_targets[f]) for f in self.planner.foot_names}
        foot = ref.swing_foot if ph.kind == "swing" else None
        target = None
        if foot is None and not p.stance_replan:
            return None
        if foot is not None:
            nominal, xi_nominal = self._anchor.get(ph.step, (np.array(ph.foot_end), xi_ref))
            t_land = ph.t1 if ph.direct_swing else t + p.touchdown_duration
            xi_land = predicted_capture_point(xi, self._xi_rate(), t_land - t)
            target = adjusted_foothold(nominal, com, xi_land, xi_nominal, ref.heading, p.max_step_adjust)
            if not step_helps(xi_land, ref.support_polygon, target):
                return None  # e.g. a hind foot when ξ leaves over the front edge
            self._anchor.setdefault(ph.step, (nominal, xi_nominal))
            footholds[foot] = target
        # Stop over ξ, but keep the margin inside the polygon the feet will stand on (ξ itself
        # may be beyond it: then the CoM stops as close as the contacts allow).
        poly_xy = [footholds[f][:2] for f in self.planner.foot_names]
        settle = max(p.min_settle, p.settle_factor / w)
        self._last = float(t)
        try:
            goal = safe_com_target(poly_xy, xi, self.planner.params.com_margin)
            self.planner.recover(t, com, com_vel, goal, settle, foot_position=feet.get(foot) if foot else None,
                                 foothold=target, touchdown_duration=p.touchdown_duration)
        except ValueError as e:  # footholds too close for the margin: keep the plan, say so
            self.reactions.append(dict(t=float(t), reason=reason, phase=ph.kind, foot=foot,
                                       step_shift=None, failed=str(e)))
            return None
        self.reactions.append(dict(
            t=float(t), reason=reason, phase=ph.kind, foot=foot,
            step_shift=None if target is None else [float(x) for x in target[:2] - self._anchor[ph.step][0][:2]],
            com_goal=[float(x) for x in goal], xi_error=float(np.linalg.norm(xi - xi_ref)),
        ))
        return self.planner.reference(t)

    def _xi_rate(self) -> np.ndarray:
        (t0, x0), (t1, x1) = self._history[0], self._history[-1]
        return (x1 - x0) / (t1 - t0) if t1 > t0 else np.zeros(2)

    def summary(self) -> dict:
        """``push_reactions`` (count), ``push_steps`` (swings put down early at an adjusted foothold),
        ``push_step_shift_max`` (m), ``push_reaction_times`` (s), ``push_xi_error_max`` (m: the
        largest capture-point error seen, whether it triggered or not)."""
        shifts = [float(np.linalg.norm(r["step_shift"])) for r in self.reactions if r["step_shift"] is not None]
        return {
            "push_reactions": len(self.reactions),
            "push_steps": len(self._anchor),
            "push_step_shift_max": max(shifts, default=0.0),
            "push_reaction_times": [r["t"] for r in self.reactions],
            "push_xi_error_max": self.xi_error_max,
        }
