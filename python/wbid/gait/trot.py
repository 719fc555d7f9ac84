"""A dynamic gait's plan (pure numpy): the commanded base motion, the gait's contact schedule and
the swing feet aimed at Raibert footholds — what the convex MPC (:mod:`wbid.trot_mpc`) and the
whole-body controller follow (issue 13).

Timeline: the robot stands for ``initial_dwell_duration``, then the gait (:data:`GAITS`, a trot by
default) starts while the commanded speed ramps smoothly (quintic) from 0 to ``speed`` over
``ramp_duration``, cruises, and ramps down so that the base travels ``distance`` (or moves for
``duration`` s); the gait stops at the first half period after the ramp down (with the trot's
half-period offsets both pairs are then down) and the robot stands ``final_dwell_duration``.

The base reference (the CoM path of the plan) is the command integrated: heading
ψ̇ = s(t) ω_cmd, ṗ = s(t) R(ψ) v_cmd (body x forward, y left), s the ramp. A swinging foot follows
:func:`~wbid.gait.trajectories.swing_trajectory` from where it lifted off to its foothold,
re-aimed at every :meth:`TrotPlanner.observe` (from the measured CoM state) until
``foothold_freeze`` of the swing: :func:`~wbid.gait.footholds.raibert_foothold` about the hip's
place at touchdown. A foot that touches down in the second half of its swing
(:meth:`TrotPlanner.touchdown`) stays in stance until its next planned lift-off; one that has no
contact when its stance begins (the contacts given to :meth:`TrotPlanner.observe`) keeps
swinging, straight down, until it touches or ``max_late`` has passed (a late touchdown).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .crawl import GaitReference, Phase
from .footholds import raibert_foothold
from .schedule import GAITS, Gait, GaitSchedule, leg_names
from .support import support_polygon
from .trajectories import quintic_profile, swing_trajectory

__all__ = ["TrotParams", "TrotPlanner"]

_GRID = 1e-3  # s: the base reference is integrated on this grid


@dataclass
class TrotParams:
    """Parameters of :class:`TrotPlanner` (SI units).

    ``gait``: a name of :data:`~wbid.gait.GAITS` (trot, pace, bound) or a :class:`Gait`;
    ``period`` / ``duty`` override its own. ``speed``, ``lateral_speed`` (m/s, body frame) and
    ``yaw_rate`` (rad/s): the command at cruise. ``distance`` (m, along the path) or, when it is
    None or the speed is 0, ``duration`` (s, ramps included) sets how long the robot moves.
    ``max_foot_offset``: the farthest a foothold may be from the hip's place (m). A foot not in
    contact and more than ``late_clearance`` (m) above its ground when its stance begins (a late
    touchdown) keeps swinging, straight down at ``late_descent_speed`` (m/s), for at most
    ``max_late`` s (nearer, it is put in stance: a foot a few mm short of the ground lands within
    the tick or two of the contact's settling).
    """

    gait: str | Gait = "trot"
    period: Optional[float] = None
    duty: Optional[float] = None
    speed: float = 0.5
    lateral_speed: float = 0.0
    yaw_rate: float = 0.0
    distance: Optional[float] = 2.0
    duration: Optional[float] = None
    ramp_duration: float = 1.0
    initial_dwell_duration: float = 0.3
    final_dwell_duration: float = 0.5
    step_height: float = 0.08
    max_foot_offset: float = 0.15
    foothold_freeze: float = 0.8
    max_late: float = 0.05
    late_descent_speed: float = 0.3
    late_clearance: float = 0.01

    def resolved_gait(self) -> Gait:
        if isinstance(self.gait, str) and self.gait not in GAITS:
            raise ValueError(f"unknown gait {self.gait!r} (known: {sorted(GAITS)})")
        g = GAITS[self.gait] if isinstance(self.gait, str) else self.gait
        return Gait(g.name, self.period if self.period is not None else g.period,
                    self.duty if self.duty is not None else g.duty, dict(g.offsets))

    def validate(self) -> None:
        for name in ("speed", "lateral_speed", "yaw_rate"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        for name in ("ramp_duration", "initial_dwell_duration", "final_dwell_duration", "step_height"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.distance is not None and not (math.isfinite(self.distance) and self.distance >= 0):
            raise ValueError(f"distance must be >= 0 m, got {self.distance!r}")
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration >= 0):
            raise ValueError(f"duration must be >= 0 s, got {self.duration!r}")
        if not self.max_foot_offset > 0 or not 0.0 <= self.foothold_freeze <= 1.0:
            raise ValueError("max_foot_offset must be > 0 m and foothold_freeze in [0, 1]")
        if not (self.max_late >= 0 and self.late_descent_speed >= 0):
            raise ValueError("max_late and late_descent_speed must be >= 0")
        if self.resolved_gait().duty >= 1.0:
            raise ValueError("a dynamic gait needs a duty factor < 1 (its feet must swing)")


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class TrotPlanner:
    """The plan of a dynamic gait for the feet ``foot_names`` of a quadruped standing on
    ``initial_feet`` ({foot: (3,) world}) with its CoM at ``initial_com``, facing
    ``initial_heading``. :meth:`reference` gives the :class:`GaitReference` of an instant (the
    CoM path, heading, stance set, every swinging foot's trajectory in ``swings``),
    :meth:`base_reference` / :meth:`contact_table` what an MPC's horizon needs."""

    def __init__(self, foot_names: Sequence[str], initial_feet: dict, initial_com, params: Optional[TrotParams] = None,
                 initial_heading: float = 0.0, gravity: float = 9.81):
        self.params = p = params or TrotParams()
        p.validate()
        self.feet = tuple(foot_names)
        self.gait = p.resolved_gait()
        feet0 = {f: np.asarray(initial_feet[f], dtype=float).reshape(3) for f in self.feet}
        # leg names from the feet's places in the robot's heading frame
        R0 = _rot(-initial_heading)
        local = {f: np.r_[R0 @ (feet0[f][:2] - np.asarray(initial_com)[:2]), 0.0] for f in self.feet}
        self.legs = leg_names(local)
        self.com0 = np.asarray(initial_com, dtype=float).reshape(3).copy()
        self.heading0 = float(initial_heading)
        self.ground = {f: float(feet0[f][2]) for f in self.feet}
        self.hip_offsets = {f: local[f][:2].copy() for f in self.feet}  # heading frame, about the CoM
        self.gravity = float(gravity)

        self._timeline()
        self.schedule = GaitSchedule(self.gait, self.legs, t0=self.t_go)
        self._integrate()
        # per foot: lift-off time and point of the current swing, its foothold, an early touchdown
        self._lift: dict = {f: None for f in self.feet}
        self._target: dict = {f: feet0[f].copy() for f in self.feet}
        self._landed: dict = {f: None for f in self.feet}
        self._down: dict = {f: None for f in self.feet}  # start of the stance a contact confirmed
        self._late: dict = {f: None for f in self.feet}  # (stance start, point) of a late touchdown
        self.late_touchdowns = 0
        self._feet = {f: feet0[f].copy() for f in self.feet}  # the last observed feet
        self._com, self._com_vel, self._yaw = self.com0.copy(), np.zeros(3), self.heading0
        self._phase: Optional[Phase] = None

    # ------------------------------------------------------------------ the plan's timeline
    def _timeline(self) -> None:
        p = self.params
        self.t_go = p.initial_dwell_duration
        speed = math.hypot(p.speed, p.lateral_speed)
        ramp = p.ramp_duration
        if p.distance is not None and speed > 0:
            ramp = min(ramp, p.distance / speed)  # a short trip never reaches the full speed
            self.cruise = p.distance / speed - ramp
        else:
            moving = p.duration if p.duration is not None else 0.0
            ramp = min(ramp, 0.5 * moving)
            self.cruise = moving - 2.0 * ramp
        self.ramp = ramp
        t_end = self.t_go + 2.0 * ramp + self.cruise
        half = 0.5 * self.gait.period
        self.t_stop = self.t_go + half * max(1, math.ceil((t_end - self.t_go) / half - 1e-9))
        self.duration = self.t_stop + p.final_dwell_duration

    def speed_scale(self, t: float) -> tuple[float, float]:
        """The command's ramp s(t) in [0, 1] and its rate ṡ (1/s)."""
        r, t1 = self.ramp, self.t_go + self.ramp + self.cruise
        if r <= 0:
            return (1.0 if self.t_go <= t < t1 else 0.0), 0.0
        if t < self.t_go + r:
            s, ds, _ = quintic_profile((t - self.t_go) / r)
            return (s, ds / r) if t > self.t_go else (0.0, 0.0)
        if t < t1:
            return 1.0, 0.0
        s, ds, _ = quintic_profile((t - t1) / r)
        return (1.0 - s, -ds / r) if t < t1 + r else (0.0, 0.0)

    def _integrate(self) -> None:
        """The base reference on a 1 ms grid (trapezoidal integration of the ramped command)."""
        p = self.params
        n = int(math.ceil(self.duration / _GRID)) + 2
        self._t = np.arange(n) * _GRID
        s = np.array([self.speed_scale(t) for t in self._t])
        rate = p.yaw_rate * s[:, 0]
        psi = self.heading0 + np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * _GRID)])
        vb = np.array([p.speed, p.lateral_speed])
        c, si = np.cos(psi), np.sin(psi)
        along = np.stack([c * vb[0] - si * vb[1], si * vb[0] + c * vb[1]], axis=1)  # R(ψ) v_b
        vel = s[:, :1] * along
        acc = s[:, 1:] * along + rate[:, None] * np.stack([-vel[:, 1], vel[:, 0]], axis=1)  # ṡ R v_b + ψ̇ e_z × v
        pos = self.com0[:2] + np.concatenate([[[0.0, 0.0]], np.cumsum(0.5 * (vel[1:] + vel[:-1]) * _GRID, axis=0)])
        self._psi, self._rate = psi, rate
        self._yaw_acc = p.yaw_rate * s[:, 1]
        self._pos, self._vel, self._acc = pos, vel, acc

    def base_reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float, float]:
        """(CoM position, velocity, acceleration (3 each, world), heading, its rate and
        acceleration) of the plan at ``t`` (held after the end)."""
        x = min(max(float(t), 0.0), self._t[-1]) / _GRID
        i = min(int(x), len(self._t) - 2)
        w = x - i

        def at(a):
            return (1.0 - w) * a[i] + w * a[i + 1]

        pos = np.r_[at(self._pos), self.com0[2]]
        vel = np.r_[at(self._vel), 0.0]
        acc = np.r_[at(self._acc), 0.0]
        return pos, vel, acc, float(at(self._psi)), float(at(self._rate)), float(at(self._yaw_acc))

    @property
    def planned_distance(self) -> float:
        """The length of the path (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self._pos, axis=0), axis=1)))

    def planned_chord(self) -> np.ndarray:
        """The planned base displacement start → end (2, world)."""
        return self._pos[-1] - self._pos[0]

    # ------------------------------------------------------------------ contacts
    def gait_active(self, t: float) -> bool:
        return self.t_go <= t < self.t_stop

    def in_stance(self, foot: str, t: float) -> bool:
        """Whether ``foot`` is planned in stance at ``t`` (an early touchdown included)."""
        if not self.gait_active(t):
            return True
        if self.schedule.in_stance(foot, t):
            late = self._late[foot]
            return late is None or abs(late[0] - self._stance_start(foot, t)) > 1e-9
        landed = self._landed[foot]
        return landed is not None and landed[0] <= t < landed[1]

    def contact_table(self, t: float, dt: float, n: int) -> np.ndarray:
        """(n, feet) booleans: the feet in stance at ``t + k dt``, k = 0 .. n − 1 (the MPC's
        schedule, in the order of ``feet``)."""
        return np.array([[self.in_stance(f, t + k * dt) for f in self.feet] for k in range(int(n))], dtype=bool)

    def _stance_start(self, foot: str, t: float) -> float:
        """When the planned stance ``foot`` is in at ``t`` began."""
        return t - self.schedule.phase(foot, t) * self.gait.period

    def swing_start(self, foot: str, t: float) -> float:
        """When the swing ``foot`` is in at ``t`` began."""
        return t - self.schedule.swing_progress(foot, t) * self.gait.swing_duration

    def touchdown_candidates(self, t: float) -> list:
        """The swinging feet whose touchdown now would be accepted: early (second half of the
        swing) or late."""
        return [f for f in self.feet if not self.in_stance(f, t)
                and (self._late[f] is not None or self.schedule.swing_progress(f, t) > 0.5)]

    def touchdown_offset(self, foot: str, t: float) -> float:
        """A touchdown of the swinging ``foot`` at ``t`` against the plan (s): < 0 early (before
        the planned touchdown), > 0 late (after its stance began)."""
        late = self._late[foot]
        return t - late[0] if late is not None else -self.schedule.time_to_touchdown(foot, t)

    def touchdown(self, foot: str, t: float, position) -> bool:
        """The swinging ``foot`` touched down at ``t`` at ``position``: it is in stance until its
        next planned lift-off. Returns False when it was in stance already."""
        if self.in_stance(foot, t):
            return False
        if self._late[foot] is not None:  # a late touchdown, now: its stance is confirmed
            self._late[foot] = None
            self._down[foot] = self._stance_start(foot, t)
        else:  # early: in stance until the planned lift-off
            self._landed[foot] = (float(t), t + self.schedule.time_to_touchdown(foot, t) + 1e-9)
        self._target[foot] = np.asarray(position, dtype=float).reshape(3).copy()
        return True

    # ------------------------------------------------------------------ feedback
    def observe(self, t: float, com, com_vel, yaw: float, feet: dict, contacts: Optional[dict] = None) -> None:
        """The measured state at ``t`` (the controller's CoM, its velocity, the base's yaw and the
        feet, world; ``contacts`` {foot: touching}, None: not known): records lift-offs, re-aims
        the swinging feet's footholds, starts a late touchdown (no contact when a stance begins)."""
        self._com, self._com_vel, self._yaw = (np.asarray(com, float).copy(), np.asarray(com_vel, float).copy(),
                                               float(yaw))
        p = self.params
        for f in self.feet:
            if contacts is not None and self.gait_active(t) and self.schedule.in_stance(f, t):
                start = self._stance_start(f, t)
                confirmed = self._down[f] is not None and abs(self._down[f] - start) < 1e-9
                if not confirmed and self._late[f] is None:
                    high = float(feet[f][2]) - self.ground[f] > p.late_clearance
                    if contacts[f] or not high or self._landed[f] is not None or t - start > p.max_late or p.max_late == 0:
                        self._down[f] = start
                    else:  # its stance began, the foot is not down: keep it swinging, downwards
                        self._late[f] = (start, self._target[f].copy())
                        self.late_touchdowns += 1
                elif self._late[f] is not None and t - self._late[f][0] > p.max_late:
                    self._late[f] = None  # waited long enough: stance where it is
                    self._down[f] = start
            if self.in_stance(f, t):
                if self._landed[f] is not None and t >= self._landed[f][1]:
                    self._landed[f] = None
                self._feet[f] = np.asarray(feet[f], float).copy()
                continue
            t_lift = self.swing_start(f, t)
            if self._lift[f] is None or abs(self._lift[f][0] - t_lift) > 1e-6:
                self._lift[f] = (t_lift, self._feet[f].copy())  # where it stood last
            if self.schedule.swing_progress(f, t) <= p.foothold_freeze:
                self._target[f] = self._foothold(f, t)

    def _foothold(self, foot: str, t: float) -> np.ndarray:
        p, g = self.params, self.gait
        t_td = self.schedule.time_to_touchdown(foot, t)
        _, v_cmd, _, psi_cmd, rate_cmd, _ = self.base_reference(t + t_td)
        yaw_td = self._yaw + rate_cmd * t_td
        hip = self._com[:2] + _rot(yaw_td - self.heading0) @ self.hip_offsets[foot] + v_cmd[:2] * t_td
        return raibert_foothold(hip, self._com_vel[:2], v_cmd[:2], g.stance_duration, self.com0[2] - self.ground[foot],
                                yaw_rate_cmd=rate_cmd, ground_height=self.ground[foot],
                                max_offset=p.max_foot_offset, gravity=self.gravity)

    def foothold(self, foot: str) -> np.ndarray:
        """Where ``foot`` stands, or its planned touchdown point while it swings."""
        return self._target[foot].copy()

    def swing(self, foot: str, t: float):
        """(p, v, a) of the swinging ``foot``'s trajectory at ``t`` (straight down from its
        foothold in a late touchdown)."""
        late = self._late[foot]
        if late is not None:
            down = np.array([0.0, 0.0, -self.params.late_descent_speed])
            return late[1] + down * (t - late[0]), down, np.zeros(3)
        t_lift, p0 = self._lift[foot] if self._lift[foot] is not None else (self.swing_start(foot, t), self._feet[foot])
        return swing_trajectory(p0, self._target[foot], self.params.step_height, self.gait.swing_duration, t - t_lift)

    # ------------------------------------------------------------------ the reference
    def reference(self, t: float) -> GaitReference:
        """The plan at ``t``: the CoM path and heading, the stance set (load 1), each swinging
        foot's trajectory (``swings``; ``swing_foot`` is the first of them, for the logs)."""
        pos, vel, acc, psi, rate, yaw_acc = self.base_reference(t)
        stance = {f for f in self.feet if self.in_stance(f, t)}
        swings = {f: self.swing(f, t) for f in self.feet if f not in stance}
        first = next(iter(swings), None)
        footholds = {f: (self._feet[f] if f in stance else self._target[f]).copy() for f in self.feet}
        ph = self._phase
        if ph is None or ph.footholds.keys() != stance:
            kind = "trot" if self.gait_active(t) else "stand"
            self._phase = ph = Phase(kind=kind, t0=float(t), t1=float(t), footholds={f: footholds[f] for f in stance})
        poly = support_polygon(np.array([footholds[f][:2] for f in sorted(stance)])) if stance else np.zeros((0, 2))
        sw = swings.get(first)
        return GaitReference(
            t=float(t), com_pos=pos, com_vel=vel, com_acc=acc, heading=psi, heading_vel=rate, heading_acc=yaw_acc,
            stance=stance, swing_foot=first, swing_pos=None if sw is None else sw[0],
            swing_vel=None if sw is None else sw[1], swing_acc=None if sw is None else sw[2],
            load={f: 1.0 if f in stance else 0.0 for f in self.feet}, phase=ph, foot_targets=footholds,
            support_polygon=poly, swings=swings,
        )
