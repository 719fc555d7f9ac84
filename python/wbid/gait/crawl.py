"""Static-walk (crawl) gait planner (pure numpy).

The planner precomputes a list of :class:`Phase` objects and answers, for any
time ``t``, a :class:`GaitReference` (CoM / swing-foot references, stance set
and per-foot load factors) meant to be tracked by a whole-body controller.

Gait structure
--------------
::

    [dwell]                                     initial dwell, all feet loaded
    for every cycle k, for every foot f in foot_names order:
        com_shift   CoM (and heading) move with a rest-to-rest quintic to a
                    point of the support polygon of the *other* feet that
                    keeps >= com_margin from every edge
        unload      CoM still; load[f] ramps 1 -> 0 (smooth_ramp)
        swing       CoM still; f follows swing_trajectory to its new foothold
        load        CoM still; load[f] ramps 0 -> 1
    com_shift       final re-centering of the CoM in the full support polygon
    [dwell]         optional final dwell

Because the CoM only moves while *all* feet are in contact, and each
com_shift goes in a straight line between two points that both keep the
margin w.r.t. sub-polygons of the current (convex) full support polygon, the
CoM keeps the margin w.r.t. the current support polygon at all times.
The CoM reference is C2 (rest-to-rest quintics joined at rest), and its height
is held at the initial CoM height.

CoM target rule
---------------
Before the swing of foot ``f`` the *preferred* CoM position is the centroid
of the footholds as they will be *after* this step (``f`` already at its new
foothold), plus the initial CoM-to-centroid offset rotated with the heading.
The CoM target is the point closest to that preferred point that keeps at
least ``com_margin`` to every edge of the support triangle of the other feet
(:func:`~wbid.gait.support.safe_com_target`). This advances the CoM by
``step_length / n_feet`` per step (it is a "forward-moving target"), and
leaves the triangle only the minimal sideways sway needed for the required
margin; the margin is the knob trading sway for robustness. (The incenter
would maximize the margin but makes the body sway much more.)

Footholds and heading (turning)
-------------------------------
The planner keeps a sequence of reference body poses ``(c_k, psi_k)`` (xy
position, yaw) per cycle: ``c_0`` = initial CoM xy, ``psi_0`` =
``initial_heading``, ``dpsi = yaw_rate * cycle_duration``,
``psi_{k+1} = psi_k + dpsi`` and
``c_{k+1} = c_k + step_length * [cos, sin](psi_k + dpsi / 2)`` (the chord of
the circular arc). During cycle ``k`` each foot moves by the rigid motion
mapping pose ``k`` to pose ``k + 1``::

    target_xy = c_{k+1} + R(dpsi) (p_prev_xy - c_k),   target_z = p_prev_z

i.e. the previous foothold rotated by ``dpsi`` about the reference CoM and
translated by ``step_length`` along the (mid-cycle) heading; with
``yaw_rate = 0`` this is exactly ``p_prev + step_length * heading``. The
heading reference (exposed as ``GaitReference.heading`` for the base yaw task)
advances by ``dpsi / n_feet`` during each com_shift, so after ``N`` cycles the
heading changed by ``N * dpsi`` and (without touchdown corrections) the CoM
ends at ``c_N``.

Parameters derived from speed / distance
----------------------------------------
See :meth:`CrawlParams.resolved`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from .phased_plan import PhasedPlan
from .support import chebyshev_center, safe_com_target, support_polygon
from .trajectories import (
    QUINTIC_MAX_ACC, QuinticSegment, quintic, smooth_ramp, step_down_trajectory, swing_trajectory,
)

__all__ = ["CrawlParams", "Phase", "GaitReference", "CrawlPlanner", "PHASE_KINDS"]

PHASE_KINDS = ("dwell", "com_shift", "unload", "swing", "load")
#: peak CoM acceleration (m/s²) of the first com_shift after a push recovery (a slow restart)
RECOVERY_MAX_ACC = 1.0


@dataclass
class CrawlParams:
    """Parameters of the crawl gait (SI units, radians).

    Attributes
    ----------
    step_length : signed step length per cycle along the heading [m]
        (each foot moves by this much once per cycle; negative walks backward).
    step_height : swing apex height above the higher of lift-off/touchdown [m].
    swing_duration, com_shift_duration : durations [s], > 0.
    unload_duration, load_duration : force-ramp durations before lift-off and
        after touchdown [s], >= 0 (0 removes the phase: load factor steps).
    com_margin : minimum CoM distance to every support-triangle edge [m].
    n_cycles : number of cycles (every foot steps once per cycle).
    distance : if given, overrides ``n_cycles`` (see :meth:`resolved`).
    forward_speed : if given, overrides ``step_length`` (see :meth:`resolved`).
    yaw_rate : average turning rate [rad/s]; the heading turns by
        ``yaw_rate * cycle_duration`` per cycle.
    initial_dwell_duration : standing still before the first com_shift [s].
    final_dwell_duration : standing still after the final re-centering [s].
    """

    step_length: float = 0.1
    step_height: float = 0.08
    swing_duration: float = 0.5
    com_shift_duration: float = 0.6
    unload_duration: float = 0.1
    load_duration: float = 0.1
    com_margin: float = 0.04
    n_cycles: int = 2
    distance: Optional[float] = None
    forward_speed: Optional[float] = None
    yaw_rate: float = 0.0
    initial_dwell_duration: float = 0.5
    final_dwell_duration: float = 0.0

    @property
    def step_duration(self) -> float:
        """Duration of one foot step (com_shift + unload + swing + load) [s]."""
        return (
            self.com_shift_duration + self.unload_duration + self.swing_duration + self.load_duration
        )

    def cycle_duration(self, n_feet: int = 4) -> float:
        """Duration of one cycle, ``n_feet * step_duration`` [s]."""
        return n_feet * self.step_duration

    def resolved(self, n_feet: int = 4) -> "CrawlParams":
        """Validated copy with ``forward_speed`` / ``distance`` folded in.

        Rules (the returned copy has ``forward_speed = distance = None``):

        * ``forward_speed`` only: the durations are kept and
          ``step_length = forward_speed * cycle_duration``.
        * ``distance`` only: ``n_cycles = ceil(|distance| / |step_length|)``
          and ``step_length = distance / n_cycles`` (so the distance is exact
          and steps are never longer than requested).
        * both: the nominal step ``forward_speed * cycle_duration`` gives
          ``n_cycles = ceil(|distance| / |nominal step|)``,
          ``step_length = distance / n_cycles``, and the four phase durations
          are scaled by ``step_length / nominal step`` (<= 1) so the average
          speed is exactly ``forward_speed``.
        * ``distance == 0`` gives ``n_cycles = 0`` (no step).
        """
        p = dataclasses.replace(self)
        for name in ("swing_duration", "com_shift_duration"):
            if not getattr(p, name) > 0.0:
                raise ValueError(f"{name} must be > 0")
        for name in (
            "unload_duration",
            "load_duration",
            "initial_dwell_duration",
            "final_dwell_duration",
            "step_height",
            "com_margin",
        ):
            if getattr(p, name) < 0.0:
                raise ValueError(f"{name} must be >= 0")
        if int(p.n_cycles) != p.n_cycles or p.n_cycles < 0:
            raise ValueError("n_cycles must be a non-negative integer")
        p.n_cycles = int(p.n_cycles)

        if p.forward_speed is not None:
            nominal = p.forward_speed * p.cycle_duration(n_feet)
            if p.distance is not None:
                if p.distance == 0.0:
                    p.n_cycles = 0
                else:
                    if nominal == 0.0 or nominal * p.distance < 0.0:
                        raise ValueError("distance and forward_speed must be nonzero with the same sign")
                    p.n_cycles = max(1, math.ceil(abs(p.distance / nominal) - 1e-9))
                    p.step_length = p.distance / p.n_cycles
                    scale = p.step_length / nominal
                    p.com_shift_duration *= scale
                    p.unload_duration *= scale
                    p.swing_duration *= scale
                    p.load_duration *= scale
            else:
                p.step_length = nominal
        elif p.distance is not None:
            if p.distance == 0.0:
                p.n_cycles = 0
            else:
                if p.step_length == 0.0:
                    raise ValueError("distance given with step_length == 0")
                p.n_cycles = max(1, math.ceil(abs(p.distance / p.step_length) - 1e-9))
                p.step_length = p.distance / p.n_cycles
        p.forward_speed = None
        p.distance = None
        return p


@dataclass(eq=False)
class Phase:
    """One phase of the plan, active on ``[t0, t1)``.

    Attributes
    ----------
    kind : one of ``PHASE_KINDS``.
    t0, t1 : start / end time [s].
    foot : stepping foot for unload / swing / load phases, else None.
    step : global step index ``cycle * n_feet + i`` (-1 for dwell / final).
    cycle : cycle index (-1 for dwell / final phases).
    com_start, com_end : CoM reference (3,) at ``t0`` / ``t1`` (equal unless
        ``kind == "com_shift"``).
    heading_start, heading_end : heading reference at ``t0`` / ``t1`` [rad].
    footholds : contact position (3,) of every foot during the phase; for the
        stepping foot this is its lift-off position during unload / swing and
        its touchdown position during load.
    foot_start, foot_end : swing only: lift-off point and planned touchdown.
    traj_duration : duration of the underlying trajectory; differs from
        ``t1 - t0`` only for a swing shortened/extended by a touchdown report.
    touchdown_time : swing only: reported touchdown time, if any.
    com_segment : a re-planned CoM reference (:meth:`CrawlPlanner.recover`) that overrides
        ``com_start`` / ``com_end`` while set; consecutive phases share it.
    direct_swing : swing only: :func:`~wbid.gait.trajectories.step_down_trajectory` from
        ``foot_start`` to ``foot_end`` (a recovery step put down from mid-air) instead of the
        lift / apex / lower arc.
    resume_step : recovery com_shift only: the step the plan resumes with after it.
    """

    kind: str
    t0: float
    t1: float
    foot: Optional[str] = None
    step: int = -1
    cycle: int = -1
    com_start: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_end: np.ndarray = field(default_factory=lambda: np.zeros(3))
    heading_start: float = 0.0
    heading_end: float = 0.0
    footholds: dict = field(default_factory=dict)
    foot_start: Optional[np.ndarray] = None
    foot_end: Optional[np.ndarray] = None
    traj_duration: float = 0.0
    touchdown_time: Optional[float] = None
    com_segment: Optional[QuinticSegment] = None
    direct_swing: bool = False
    resume_step: Optional[int] = None

    @property
    def duration(self) -> float:
        return self.t1 - self.t0


@dataclass(eq=False)
class GaitReference:
    """Planner output at one instant (world frame, SI units).

    ``stance`` holds the feet that should be in contact (the stepping foot is
    in stance during unload and load, with a partial ``load``); ``load[f]`` in
    [0, 1] is meant to scale the maximum normal force of foot ``f``.
    ``foot_targets[f]`` is the foothold ``f`` stands on, or, during its swing,
    the planned touchdown point. ``support_polygon`` is the CCW convex hull
    (k, 2) of the stance footholds. ``heading*`` is the base yaw reference. ``swing_yaw`` is
    (yaw, rate, acceleration) of a swinging sole (:class:`~wbid.gait.BipedPlanner`; None for a
    point foot, whose orientation is free). ``swings`` ({foot: (p, v, a)}): the trajectory of
    every swinging foot when several swing at once (a trot's; None: only ``swing_foot``).
    ``forces`` ({foot: (3,) N, world}): contact forces planned for the stance feet (an MPC's;
    the controller tracks them with force tasks), or None.
    """

    t: float
    com_pos: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    heading: float
    heading_vel: float
    heading_acc: float
    stance: set
    swing_foot: Optional[str]
    swing_pos: Optional[np.ndarray]
    swing_vel: Optional[np.ndarray]
    swing_acc: Optional[np.ndarray]
    load: dict
    phase: Phase
    foot_targets: dict
    support_polygon: np.ndarray
    swing_yaw: Optional[tuple] = None
    swings: Optional[dict] = None
    forces: Optional[dict] = None


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class CrawlPlanner(PhasedPlan):
    """Static crawl planner (see module docstring for the gait and rules).

    Parameters
    ----------
    foot_names : stepping order, e.g. ``["LH", "LF", "RH", "RF"]`` (>= 4 feet).
    initial_feet : initial foothold (3,) of every foot, world frame.
    initial_com : initial CoM position (3,); its height is kept constant.
    params : :class:`CrawlParams` (resolved with :meth:`CrawlParams.resolved`).
    initial_heading : initial heading (yaw) of the walking direction [rad].
    start_time : time of the plan's start [s] (a plan that continues another,
        :class:`~wbid.gait.CommandedCrawl`; times before it answer the first phase).

    Raises ``ValueError`` if some support triangle is too small for
    ``com_margin``.
    """

    def __init__(
        self,
        foot_names: Sequence[str],
        initial_feet: dict,
        initial_com,
        params: Optional[CrawlParams] = None,
        initial_heading: float = 0.0,
        start_time: float = 0.0,
    ):
        names = list(foot_names)
        if len(names) < 4:
            raise ValueError("a static crawl needs at least 4 feet")
        if len(set(names)) != len(names):
            raise ValueError("duplicate foot names")
        missing = [n for n in names if n not in initial_feet]
        if missing:
            raise ValueError(f"initial_feet misses {missing}")
        self.foot_names: tuple = tuple(names)
        n_feet = len(names)
        self.input_params = params if params is not None else CrawlParams()
        self.params: CrawlParams = self.input_params.resolved(n_feet)
        p = self.params

        feet = {n: np.asarray(initial_feet[n], dtype=float).reshape(3).copy() for n in names}
        com0 = np.asarray(initial_com, dtype=float).reshape(3).copy()
        self.initial_feet = {n: v.copy() for n, v in feet.items()}
        self.initial_com = com0.copy()
        self.initial_heading = float(initial_heading)

        self.cycle_duration: float = p.cycle_duration(n_feet)
        self.heading_step: float = p.yaw_rate * self.cycle_duration
        self.n_cycles: int = p.n_cycles
        self.n_steps: int = n_feet * p.n_cycles
        #: average speed along the path [m/s]
        self.average_speed: float = p.step_length / self.cycle_duration

        # reference body poses per cycle
        self._psi = self.initial_heading + self.heading_step * np.arange(self.n_cycles + 1)
        c = [com0[:2].copy()]
        for k in range(self.n_cycles):
            mid = self._psi[k] + 0.5 * self.heading_step
            c.append(c[-1] + p.step_length * np.array([math.cos(mid), math.sin(mid)]))
        self._c = np.array(c)
        self._R_step = _rot(self.heading_step)
        self._offset0 = com0[:2] - self._centroid(feet)

        self._phases: list[Phase] = []
        self._t0s: list[float] = []
        t = self.start_time = float(start_time)
        if p.initial_dwell_duration > 0.0:
            t = self._add(
                Phase(
                    "dwell",
                    t,
                    t + p.initial_dwell_duration,
                    com_start=com0.copy(),
                    com_end=com0.copy(),
                    heading_start=self.initial_heading,
                    heading_end=self.initial_heading,
                    footholds=self._copy_feet(feet),
                )
            )
        self._build(t, 0, feet, com0, self.initial_heading)

    # ------------------------------------------------------------------ public

    def pose(self, cycle: int) -> tuple[np.ndarray, float]:
        """Reference body pose ``(c_k xy, psi_k)`` at the start of ``cycle``
        (``cycle = n_cycles`` gives the final pose)."""
        return self._c[cycle].copy(), float(self._psi[cycle])

    def reference(self, t: float) -> GaitReference:
        """Reference at time ``t`` (clamped to ``[start_time, duration]``)."""
        t = min(max(float(t), self.start_time), self.duration)
        ph = self.phase_at(t)
        tau = t - ph.t0
        if ph.com_segment is not None:
            cp, cv, ca = ph.com_segment.at(t)
            h, hv, ha = ph.heading_end, 0.0, 0.0
        elif ph.kind == "com_shift":
            cp, cv, ca = quintic(ph.com_start, ph.com_end, ph.duration, tau)
            h, hv, ha = quintic(ph.heading_start, ph.heading_end, ph.duration, tau)
            h, hv, ha = float(h), float(hv), float(ha)
        else:
            cp, cv, ca = ph.com_end.copy(), np.zeros(3), np.zeros(3)
            h, hv, ha = ph.heading_end, 0.0, 0.0

        load = {n: 1.0 for n in self.foot_names}
        stance = set(self.foot_names)
        targets = self._copy_feet(ph.footholds)
        swing_foot = swing_pos = swing_vel = swing_acc = None
        if ph.kind == "unload":
            load[ph.foot] = 1.0 - smooth_ramp(tau, ph.duration)
        elif ph.kind == "swing":
            stance.discard(ph.foot)
            load[ph.foot] = 0.0
            swing_foot = ph.foot
            if ph.direct_swing:
                swing_pos, swing_vel, swing_acc = step_down_trajectory(
                    ph.foot_start, ph.foot_end, ph.traj_duration, tau)
            else:
                swing_pos, swing_vel, swing_acc = swing_trajectory(
                    ph.foot_start, ph.foot_end, self.params.step_height, ph.traj_duration, tau
                )
            targets[ph.foot] = ph.foot_end.copy()
        elif ph.kind == "load":
            load[ph.foot] = smooth_ramp(tau, ph.duration)

        poly = support_polygon([ph.footholds[n][:2] for n in self.foot_names if n in stance])
        return GaitReference(
            t=t,
            com_pos=cp,
            com_vel=cv,
            com_acc=ca,
            heading=h,
            heading_vel=hv,
            heading_acc=ha,
            stance=stance,
            swing_foot=swing_foot,
            swing_pos=swing_pos,
            swing_vel=swing_vel,
            swing_acc=swing_acc,
            load=load,
            phase=ph,
            foot_targets=targets,
            support_polygon=poly,
        )

    def touchdown(self, foot: str, t: float, position) -> bool:
        """Report the actual touchdown of swinging ``foot`` at time ``t``.

        Allowed while ``foot`` is in its swing phase (early touchdown) or in
        the load phase right after it (late touchdown: the swing reference had
        already ended but contact came only now). In both cases the swing
        phase is made to end at ``t`` and the load phase (full
        ``load_duration``, ramp from 0) starts at ``t``; all later phases are
        re-planned from that instant, shifted in time, with ``position``
        recorded as the foot's foothold (support polygons, CoM targets and the
        next step of this foot use it). The CoM is at rest during
        unload/swing/load, so re-planning keeps the CoM reference C2.

        Returns True if the plan was changed, False if a touchdown was already
        reported for this step (repeated reports are ignored). Raises
        ``ValueError`` if ``foot`` is not (or no longer) stepping at ``t``.
        """
        i = self._phase_index(t)
        ph = self._phases[i]
        if ph.kind == "load" and ph.foot == foot and i > 0 and self._phases[i - 1].kind == "swing":
            i -= 1  # late touchdown, report during the load phase
        elif not (ph.kind == "swing" and ph.foot == foot and t > ph.t0):
            raise ValueError(f"touchdown of {foot!r} at t={t:.4f} while in phase {ph.kind!r} ({ph.foot})")
        swing = self._phases[i]
        if swing.touchdown_time is not None:
            return False
        pos = np.asarray(position, dtype=float).reshape(3).copy()

        new_swing = dataclasses.replace(swing, t1=float(t), touchdown_time=float(t))
        del self._phases[i:]
        del self._t0s[i:]
        self._add(new_swing)
        feet = self._copy_feet(swing.footholds)
        feet[foot] = pos
        self._after_swing(float(t), swing, feet)
        return True

    def recover(self, t: float, com, com_vel, com_goal, settle_duration: float,
                foot_position=None, foothold=None, touchdown_duration: float = 0.1) -> Phase:
        """Re-plan from ``t`` after a disturbance (push recovery, :mod:`wbid.gait.push_recovery`).

        The CoM reference becomes a :class:`QuinticSegment` from the measured ``com`` /
        ``com_vel`` (so the CoM task does not fight the motion the push gave) to rest at
        ``com_goal`` (xy; the height stays the plan's) in ``settle_duration`` s. If a foot is
        swinging at ``t`` it is put down now: a direct swing from ``foot_position`` (where the
        foot is) to ``foothold`` in ``touchdown_duration`` s, then its load phase (a recovery
        swing already under way keeps its start and timing and is only re-aimed at
        ``foothold``: restarting it would keep the foot in the air); otherwise
        all feet stay in stance (an unloading foot is loaded again). The CoM segment spans those
        phases plus a still "com_shift" phase up to its end; the following steps are then
        re-planned from the new footholds and ``com_goal`` (a stance-phase reaction restarts the
        interrupted step; the first com_shift after it is slowed, :meth:`_shift_duration`). The
        heading reference is held. Returns the phase active at ``t``. Raises ``ValueError``
        (the plan unchanged) if the new footholds leave no support triangle with
        ``com_margin``, or at or after the plan's end.
        """
        t = float(t)
        i = self._phase_index(t)
        ph = self._phases[i]
        if t >= self.duration:
            raise ValueError(f"recover at t={t:.4f}: the plan ended at {self.duration:.4f}")
        heading = self.reference(t).heading
        goal = self._com3(np.asarray(com_goal, dtype=float).reshape(-1)[:2])
        c0 = self._com3(np.asarray(com, dtype=float).reshape(-1)[:2])
        v0 = np.asarray(com_vel, dtype=float).reshape(-1)[:3].copy()
        v0[2] = 0.0  # the height reference stays constant
        seg = QuinticSegment(t, float(settle_duration), c0, v0, np.zeros(3), goal)
        saved = (list(self._phases), list(self._t0s))
        try:
            self._replan_from(t, i, ph, seg, heading, foot_position, foothold, touchdown_duration)
        except ValueError:  # e.g. footholds too close for com_margin: the plan stays as it was
            self._phases, self._t0s = saved
            raise
        return self.phase_at(t)

    def _replan_from(self, t, i, ph, seg, heading, foot_position, foothold, touchdown_duration) -> None:
        """:meth:`recover`'s re-plan: phases from index ``i`` (``ph``, active at ``t``) replaced."""
        c0, goal = seg.at(t)[0], seg.p1
        del self._phases[i:]
        del self._t0s[i:]
        retarget = ph.kind == "swing" and ph.direct_swing
        if t > ph.t0 and not retarget:  # keep the part already run (logs, touchdown bookkeeping)
            self._add(dataclasses.replace(ph, t1=t))
        still = dict(com_start=c0, com_end=goal.copy(), heading_start=heading, heading_end=heading,
                     com_segment=seg)
        feet = self._copy_feet(ph.footholds)
        if ph.kind == "swing":
            if foot_position is None or foothold is None:
                raise ValueError("recover during a swing needs foot_position and foothold")
            end = np.asarray(foothold, dtype=float).reshape(3).copy()
            if retarget:
                swing = dataclasses.replace(ph, foot_end=end, **still)
            else:
                swing = Phase("swing", t, t + float(touchdown_duration), foot=ph.foot, step=ph.step,
                              cycle=ph.cycle, footholds=feet,
                              foot_start=np.asarray(foot_position, dtype=float).reshape(3).copy(),
                              foot_end=end, traj_duration=float(touchdown_duration),
                              direct_swing=True, **still)
            self._add(swing)
            after = self._copy_feet(feet)
            after[ph.foot] = swing.foot_end.copy()
            self._after_swing(swing.t1, swing, after)
        else:
            if ph.resume_step is not None:
                resume = ph.resume_step
            elif ph.step >= 0:  # a load phase has its step done; com_shift / unload restart it
                resume = ph.step + 1 if ph.kind == "load" else ph.step
            else:  # initial dwell, or the final re-centering / dwell
                resume = 0 if i == 0 and ph.kind == "dwell" and self.n_steps > 0 else self.n_steps
            self._add(Phase("com_shift", t, seg.t1, step=ph.step, cycle=ph.cycle, footholds=feet,
                            resume_step=resume, **still))
            self._build(seg.t1, resume, feet, goal, heading, recovering=True)

    # ---------------------------------------------------------------- internal

    def _centroid(self, feet: dict) -> np.ndarray:
        return np.mean([feet[n][:2] for n in self.foot_names], axis=0)

    def _copy_feet(self, feet: dict) -> dict:
        return {n: np.array(feet[n], dtype=float) for n in self.foot_names}

    def _add(self, ph: Phase) -> float:
        """Append ``ph`` (skipped if it has zero duration); returns its end."""
        if ph.t1 > ph.t0:
            self._phases.append(ph)
            self._t0s.append(ph.t0)
        return ph.t1

    def _after_swing(self, t: float, swing: Phase, feet: dict) -> None:
        """Load phase from ``t``, then (a recovery swing) the rest of its CoM segment, then the
        steps after ``swing``'s, from ``feet``."""
        t = self._add_load(t, swing, feet)
        seg = swing.com_segment
        if seg is not None and seg.t1 > t:
            t = self._add(Phase("com_shift", t, seg.t1, step=swing.step, cycle=swing.cycle,
                                com_start=swing.com_start, com_end=seg.p1.copy(),
                                heading_start=swing.heading_end, heading_end=swing.heading_end,
                                footholds=self._copy_feet(feet), com_segment=seg,
                                resume_step=swing.step + 1))
        com = seg.p1 if seg is not None else swing.com_end
        self._build(t, swing.step + 1, feet, com.copy(), swing.heading_end, recovering=seg is not None,
                    tolerant=True)

    def _add_load(self, t: float, swing: Phase, feet: dict) -> float:
        return self._add(
            Phase(
                "load",
                t,
                t + self.params.load_duration,
                foot=swing.foot,
                step=swing.step,
                cycle=swing.cycle,
                com_start=swing.com_end.copy(),
                com_end=swing.com_end.copy(),
                heading_start=swing.heading_end,
                heading_end=swing.heading_end,
                footholds=self._copy_feet(feet),
                com_segment=swing.com_segment,
            )
        )

    def _com3(self, xy) -> np.ndarray:
        return np.array([xy[0], xy[1], self.initial_com[2]])

    def _shift_duration(self, start, goal, recovering: bool) -> float:
        """The com_shift duration: the planned one, or, for the first shift after a push
        recovery (the CoM may be far from the gait's targets), long enough that the quintic's
        peak acceleration stays below :data:`RECOVERY_MAX_ACC`."""
        T = self.params.com_shift_duration
        if recovering:
            d = float(np.linalg.norm(np.asarray(goal)[:2] - np.asarray(start)[:2]))
            T = max(T, math.sqrt(QUINTIC_MAX_ACC * d / RECOVERY_MAX_ACC))
        return T

    def _build(self, t: float, s0: int, feet: dict, com: np.ndarray, heading: float,
               recovering: bool = False, tolerant: bool = False) -> None:
        """Append the phases of steps ``s0 ..`` plus the final phases (``recovering``: after a
        push recovery, see :meth:`_shift_duration`). ``tolerant`` (a re-plan during the walk,
        e.g. after a push or an early touchdown: the footholds may be far from the nominal
        ones): a support triangle too small for ``com_margin`` gets half its inradius instead
        of failing the walk; the first plan stays strict (a bad gait is the user's error)."""
        p = self.params
        tolerant = tolerant or recovering
        nf = len(self.foot_names)
        feet = self._copy_feet(feet)
        com = self._com3(com)
        for s in range(s0, self.n_steps):
            k, j = divmod(s, nf)
            foot = self.foot_names[j]
            prev = feet[foot]
            target = prev.copy()
            target[:2] = self._c[k + 1] + self._R_step @ (prev[:2] - self._c[k])
            heading_goal = self.initial_heading + self.heading_step * (k + (j + 1) / nf)

            after = self._copy_feet(feet)
            after[foot] = target
            preferred = self._centroid(after) + _rot(heading_goal - self.initial_heading) @ self._offset0
            stance_xy = [feet[n][:2] for n in self.foot_names if n != foot]
            try:
                margin = p.com_margin
                if tolerant:
                    margin = min(margin, 0.5 * chebyshev_center(stance_xy)[1])
                goal = self._com3(safe_com_target(stance_xy, preferred, margin))
            except ValueError as e:
                raise ValueError(f"step {s} (foot {foot}): {e}") from e

            common = dict(step=s, cycle=k, footholds=self._copy_feet(feet))
            t = self._add(
                Phase(
                    "com_shift",
                    t,
                    t + self._shift_duration(com, goal, recovering),
                    com_start=com.copy(),
                    com_end=goal.copy(),
                    heading_start=heading,
                    heading_end=heading_goal,
                    **common,
                )
            )
            recovering = False
            com, heading = goal, heading_goal
            still = dict(com_start=com.copy(), com_end=com.copy(), heading_start=heading, heading_end=heading)
            t = self._add(Phase("unload", t, t + p.unload_duration, foot=foot, **still, **common))
            swing = Phase(
                "swing",
                t,
                t + p.swing_duration,
                foot=foot,
                foot_start=prev.copy(),
                foot_end=target.copy(),
                traj_duration=p.swing_duration,
                **still,
                **common,
            )
            t = self._add(swing)
            feet = after
            t = self._add_load(t, swing, feet)

        # final re-centering in the full support polygon
        psi_end = self.initial_heading + self.heading_step * self.n_cycles
        preferred = self._centroid(feet) + _rot(psi_end - self.initial_heading) @ self._offset0
        goal = self._com3(safe_com_target([feet[n][:2] for n in self.foot_names], preferred, p.com_margin))
        t = self._add(
            Phase(
                "com_shift",
                t,
                t + self._shift_duration(com, goal, recovering),
                com_start=com.copy(),
                com_end=goal.copy(),
                heading_start=heading,
                heading_end=psi_end,
                footholds=self._copy_feet(feet),
            )
        )
        if p.final_dwell_duration > 0.0:
            self._add(
                Phase(
                    "dwell",
                    t,
                    t + p.final_dwell_duration,
                    com_start=goal.copy(),
                    com_end=goal.copy(),
                    heading_start=psi_end,
                    heading_end=psi_end,
                    footholds=self._copy_feet(feet),
                )
            )
