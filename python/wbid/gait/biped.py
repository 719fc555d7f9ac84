"""Biped walking planner: footsteps, a ZMP reference through them, the CoM by ZMP preview control
(pure numpy).

Gait structure (``foot_names = (first stepping foot, other)``)::

    dwell            both feet loaded, the ZMP reference at the initial CoM
    for every step i = 1 .. n_steps, foot f_i alternating:
        double_support   the ZMP reference moves (smooth ramp) onto the stance foot (the other
                         one); f_i's load ramps 1 -> 0, the foot landed last step 0 -> 1
        swing            f_i swings to its foothold (single support, the ZMP on the stance foot)
    double_support   the ZMP moves back under the CoM's initial place from the feet (their
                     middle, for a CoM that started there); the last foot's load 0 -> 1
    dwell            standing (the CoM settles there)

Footholds: the path advances ``step_length`` per step along the heading (``pose(k)`` = (c_k,
psi_k), psi turning by ``yaw_rate`` per step duration); step i puts f_i at its initial offset
from the path (the feet's initial mid-point, rotated with the heading) at pose min(i, n - 1): the
first and the last step move a foot by one step length, the others by two, and the last step
brings the feet side by side. ``distance`` D gives ``n_steps = ceil(|D| / |step_length|) + 1``
and ``step_length = D / (n_steps - 1)``.

The CoM's height is held; its horizontal motion is the preview controller's plan for the ZMP
reference (:mod:`.preview_control`, the cart-table model at that height), so its ZMP stays on the
stance sole. Load factors in double support are ``min(1, 2 (1 - s))`` for the foot about to lift
and ``min(1, 2 s)`` for the one that landed (s the ZMP's progress): above the share of the weight
the ZMP's position gives each foot, and 0 at lift-off and at touchdown.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .crawl import GaitReference, Phase
from .phased_plan import PhasedPlan
from .preview_control import GRAVITY, plan_com
from .support import support_polygon
from .trajectories import quintic, smooth_ramp, step_down_trajectory, swing_trajectory

__all__ = ["BipedParams", "BipedPhase", "BipedPlanner"]


@dataclass
class BipedParams:
    """Parameters of the biped walk (SI units, radians).

    Attributes:
        step_length: the path's advance per step along the heading (m; negative walks back).
        step_height: swing apex above the higher of lift-off / touchdown (m).
        single_support_duration: a swing's duration (s), > 0.
        double_support_duration: the ZMP's transfer between the feet before each swing (s), > 0.
        n_steps: foot steps, 0 or >= 2 (the last one brings the feet side by side).
        distance: if given, overrides ``n_steps`` and ``step_length`` (see the module).
        yaw_rate: turning rate (rad/s); the heading turns by yaw_rate * step duration per step.
        initial_dwell_duration, final_dwell_duration: standing before / after (s), >= 0.
        preview_time: how far ahead the preview controller looks (s), > 0.
        sample_time: the CoM plan's sampling (s), > 0.
        jerk_weight: R / Q of the preview controller's cost (s⁶: jerk against ZMP error; 1e-5:
            G1's ankles saturated on 7.4 % of a 5 m walk's ticks at 1e-6, on 2.4 % at 1e-5).
        pendulum_height: the cart-table's CoM height (m); None: the initial CoM's (a walk that
            lowers the CoM during its initial dwell gives the lowered height).
        zmp_offset: where the ZMP reference stands on a stance sole: this far ahead of the
            foot frame along the sole (m; e.g. back under the ankle, where it costs the ankle
            no torque).
    """

    step_length: float = 0.2
    step_height: float = 0.05
    single_support_duration: float = 0.8
    double_support_duration: float = 0.2
    n_steps: int = 4
    distance: Optional[float] = None
    yaw_rate: float = 0.0
    initial_dwell_duration: float = 0.5
    final_dwell_duration: float = 1.0
    preview_time: float = 1.6
    sample_time: float = 0.005
    jerk_weight: float = 1e-5
    pendulum_height: Optional[float] = None
    zmp_offset: float = 0.0

    @property
    def step_duration(self) -> float:
        return self.single_support_duration + self.double_support_duration

    def resolved(self) -> "BipedParams":
        """Validated copy with ``distance`` folded in (``distance = None`` in the copy)."""
        p = dataclasses.replace(self)
        for name in ("single_support_duration", "double_support_duration", "preview_time",
                     "sample_time", "jerk_weight"):
            if not getattr(p, name) > 0.0:
                raise ValueError(f"{name} must be > 0")
        for name in ("initial_dwell_duration", "final_dwell_duration", "step_height"):
            if not getattr(p, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0")
        if p.distance is not None:
            if not math.isfinite(p.distance):
                raise ValueError(f"distance must be finite, got {p.distance}")
            if p.distance == 0.0:
                p.n_steps = 0
            else:
                if p.step_length == 0.0:
                    raise ValueError("distance given with step_length == 0")
                p.n_steps = max(1, math.ceil(abs(p.distance / p.step_length) - 1e-9)) + 1
                p.step_length = p.distance / (p.n_steps - 1)
            p.distance = None
        if int(p.n_steps) != p.n_steps or p.n_steps < 0 or p.n_steps == 1:
            raise ValueError(f"n_steps must be 0 or an integer >= 2, got {p.n_steps}")
        p.n_steps = int(p.n_steps)
        return p


@dataclass(eq=False)
class BipedPhase(Phase):
    """A :class:`~wbid.gait.Phase` of the biped walk: kind "dwell", "double_support" or "swing";
    ``foot`` the foot that lifts (double support before its swing, and the swing), ``loading``
    the foot whose load ramps up in a double support; the ZMP reference goes from ``zmp_start``
    to ``zmp_end``; a swing turns its foot from ``yaw_start`` to ``yaw_end``; ``yaws`` are the
    feet's yaws at the phase's start (``footholds`` their positions)."""

    loading: Optional[str] = None
    zmp_start: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    zmp_end: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    yaw_start: float = 0.0
    yaw_end: float = 0.0
    yaws: dict = dataclasses.field(default_factory=dict)


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class BipedPlanner(PhasedPlan):
    """Biped walking planner (see the module docstring).

    Args:
        foot_names: the two feet, the first one stepping first.
        initial_feet: initial position (3,) of each foot frame (the sole's centre), world frame.
        initial_com: initial CoM (3,); its height is held.
        params: :class:`BipedParams`.
        sole_size: (length, width) of the soles, for the support polygons (None: points).
        initial_heading: walking direction (rad); also every foot's initial yaw.

    :meth:`reference` answers a :class:`~wbid.gait.GaitReference` (its ``swing_yaw`` set during
    swings). Raises ValueError for a bad parameter or a foot list that is not two feet.
    """

    def __init__(self, foot_names: Sequence[str], initial_feet: dict, initial_com,
                 params: Optional[BipedParams] = None, sole_size=None, initial_heading: float = 0.0):
        names = tuple(foot_names)
        if len(names) != 2 or names[0] == names[1]:
            raise ValueError(f"a biped walk needs two distinct feet, got {names}")
        missing = [n for n in names if n not in initial_feet]
        if missing:
            raise ValueError(f"initial_feet misses {missing}")
        self.foot_names = names
        self.input_params = params if params is not None else BipedParams()
        self.params = p = self.input_params.resolved()
        self.sole_size = None if sole_size is None else (float(sole_size[0]), float(sole_size[1]))
        feet = {n: np.asarray(initial_feet[n], dtype=float).reshape(3).copy() for n in names}
        self.initial_feet = {n: f.copy() for n, f in feet.items()}
        self.initial_com = np.asarray(initial_com, dtype=float).reshape(3).copy()
        self.initial_heading = float(initial_heading)
        self.n_steps = p.n_steps
        #: path advances (the poses after the first): the walk's "cycles" for the summary
        self.n_cycles = max(0, p.n_steps - 1)
        self.average_speed = p.step_length / p.step_duration

        dpsi = p.yaw_rate * p.step_duration
        self._psi = self.initial_heading + dpsi * np.arange(self.n_cycles + 1)
        mid = 0.5 * (feet[names[0]][:2] + feet[names[1]][:2])
        c = [mid]
        for k in range(self.n_cycles):
            heading = self._psi[k] + 0.5 * dpsi
            c.append(c[-1] + p.step_length * np.array([math.cos(heading), math.sin(heading)]))
        self._c = np.array(c)
        R0 = _rot(-self.initial_heading)
        self._offset = {n: R0 @ (feet[n][:2] - mid) for n in names}
        self._com_offset = self.initial_com[:2] - mid

        self._phases: list[BipedPhase] = []
        self._build(feet)
        self._t0s = [ph.t0 for ph in self._phases]
        self._plan_com()

    # ------------------------------------------------------------------ public
    @property
    def omega(self) -> float:
        """The pendulum's natural frequency sqrt(g / h) (1/s): the DCM is c + ċ / omega."""
        return math.sqrt(GRAVITY / self._height)

    def pose(self, cycle: int) -> tuple[np.ndarray, float]:
        """Path pose ``(c_k xy, psi_k)`` after ``cycle`` advances (``n_cycles``: the last)."""
        return self._c[cycle].copy(), float(self._psi[cycle])

    def zmp_reference(self, t: float) -> np.ndarray:
        """The ZMP reference (xy) at ``t``."""
        ph = self.phase_at(t)
        s = smooth_ramp(t - ph.t0, ph.duration) if ph.kind == "double_support" else 1.0
        return ph.zmp_start + s * (ph.zmp_end - ph.zmp_start)

    def reference(self, t: float) -> GaitReference:
        """Reference at ``t`` (clamped to ``[0, duration]``)."""
        p = self.params
        t = min(max(float(t), 0.0), self.duration)
        ph = self.phase_at(t)
        tau = t - ph.t0
        plan = next(c for c in reversed(self._com_plans) if c.t0 <= t or c is self._com_plans[0])
        xy, vxy, axy = plan.at(t)
        cp = np.array([xy[0], xy[1], self.initial_com[2]])
        cv = np.array([vxy[0], vxy[1], 0.0])
        ca = np.array([axy[0], axy[1], 0.0])
        h, hv, ha = quintic(ph.heading_start, ph.heading_end, ph.duration, tau)

        load = {n: 1.0 for n in self.foot_names}
        stance = set(self.foot_names)
        targets = {n: f.copy() for n, f in ph.footholds.items()}
        swing = dict(swing_foot=None, swing_pos=None, swing_vel=None, swing_acc=None)
        swing_yaw = None
        if ph.kind == "double_support":
            s = smooth_ramp(tau, ph.duration)
            if ph.foot is not None:
                load[ph.foot] = min(1.0, 2.0 * (1.0 - s))
            if ph.loading is not None:
                load[ph.loading] = min(1.0, 2.0 * s)
        elif ph.kind == "swing":
            stance.discard(ph.foot)
            load[ph.foot] = 0.0
            if ph.direct_swing:  # a recovery step put down from mid-air
                pos, vel, acc = step_down_trajectory(ph.foot_start, ph.foot_end, ph.traj_duration, tau)
            else:
                pos, vel, acc = swing_trajectory(ph.foot_start, ph.foot_end, p.step_height, ph.traj_duration, tau)
            swing = dict(swing_foot=ph.foot, swing_pos=pos, swing_vel=vel, swing_acc=acc)
            swing_yaw = tuple(float(x) for x in quintic(ph.yaw_start, ph.yaw_end, ph.duration, tau))
            targets[ph.foot] = ph.foot_end.copy()
        poly = support_polygon(np.vstack([self._sole_corners(ph.footholds[n], ph.yaws[n]) for n in stance]))
        return GaitReference(
            t=t, com_pos=cp, com_vel=cv, com_acc=ca, heading=float(h), heading_vel=float(hv),
            heading_acc=float(ha), stance=stance, load=load, phase=ph, foot_targets=targets,
            support_polygon=poly, swing_yaw=swing_yaw, **swing,
        )

    def recover(self, t: float, com, com_vel, foot: str, foothold, double_support: float = 0.1,
                single_support: float = 0.4, foot_position=None) -> BipedPhase:
        """Re-plan from ``t`` after a push: ``foot`` steps to ``foothold`` — with both feet down
        a double support of ``double_support`` s moves the ZMP onto the other foot, then a swing
        of ``single_support`` s; a swinging ``foot`` is put down from ``foot_position`` (where it
        is) in ``single_support`` s —, the ZMP moves onto the new foothold, then back under the
        CoM's place relative to the feet, standing; the CoM is planned again from the measured
        ``com`` / ``com_vel`` (the steps planned after ``t`` are dropped: the robot stops).
        Returns the phase active at ``t``. Raises ValueError while the other foot swings, for a
        swinging foot without ``foot_position``, or at the plan's end."""
        t = float(t)
        ph = self.phase_at(t)
        swinging = ph.kind == "swing"
        if t >= self.duration or (swinging and (ph.foot != foot or foot_position is None)):
            raise ValueError(f"recover at t={t:.4f}: {foot} cannot step now (phase {ph.kind!r} of "
                             f"{ph.foot}{'' if foot_position is not None else ', no foot position'})")
        names = self.foot_names
        stance = names[1] if foot == names[0] else names[0]
        feet = {n: f.copy() for n, f in ph.footholds.items()}
        yaws = dict(ph.yaws)
        heading = float(quintic(ph.heading_start, ph.heading_end, ph.duration, t - ph.t0)[0])
        zmp_now = self.zmp_reference(t)
        i = self._phases.index(ph)
        del self._phases[i:]
        if t > ph.t0:
            self._add(dataclasses.replace(ph, t1=t))
        target = np.asarray(foothold, dtype=float).reshape(3).copy()

        def phase(kind, t0, T, **kw):
            return BipedPhase(kind, t0, t0 + T, footholds={n: f.copy() for n, f in feet.items()}, yaws=dict(yaws),
                              heading_start=heading, heading_end=heading, **kw)

        z_stance = feet[stance][:2].copy()
        if swinging:  # put down from where it is, turning on to its planned yaw
            yaw = float(quintic(ph.yaw_start, ph.yaw_end, ph.duration, t - ph.t0)[0])
            s = self._add(phase("swing", t, single_support, foot=foot,
                                foot_start=np.asarray(foot_position, dtype=float).reshape(3).copy(),
                                foot_end=target, traj_duration=single_support, direct_swing=True,
                                zmp_start=z_stance, zmp_end=z_stance, yaw_start=yaw, yaw_end=ph.yaw_end))
            yaws[foot] = ph.yaw_end
        else:
            s = self._add(phase("double_support", t, double_support, foot=foot, zmp_start=zmp_now,
                                zmp_end=z_stance))
            s = self._add(phase("swing", s, single_support, foot=foot, foot_start=feet[foot].copy(),
                                foot_end=target, traj_duration=single_support, zmp_start=z_stance,
                                zmp_end=z_stance, yaw_start=yaws[foot], yaw_end=yaws[foot]))
        feet[foot] = target
        s = self._add(phase("double_support", s, self.params.double_support_duration, loading=foot,
                            zmp_start=z_stance, zmp_end=target[:2].copy()))
        middle = (0.5 * (feet[names[0]][:2] + feet[names[1]][:2])
                  + _rot(heading - self.initial_heading) @ self._com_offset)
        s = self._add(phase("double_support", s, self.params.double_support_duration,
                            zmp_start=target[:2].copy(), zmp_end=middle))
        self._add(phase("dwell", s, max(self.params.final_dwell_duration, 1.0), zmp_start=middle, zmp_end=middle))
        self._t0s = [p.t0 for p in self._phases]
        x0 = np.zeros((3, 2))
        x0[0] = np.asarray(com, dtype=float)[:2]
        x0[1] = np.asarray(com_vel, dtype=float)[:2]
        self._plan_com(t, x0)
        return self.phase_at(t)

    def touchdown(self, foot: str, t: float, position) -> bool:
        """A touchdown the simulator saw before the swing's end: the plan keeps its timing (the
        CoM plan would need the whole ZMP reference again); returns False."""
        return False

    # ---------------------------------------------------------------- internal
    def _sole_corners(self, foot, yaw: float) -> np.ndarray:
        if self.sole_size is None:
            return np.asarray(foot, dtype=float)[None, :2]
        half = 0.5 * np.array(self.sole_size)
        corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half
        return np.asarray(foot, dtype=float)[:2] + corners @ _rot(yaw).T

    def _foothold(self, foot: str, k: int, z: float) -> np.ndarray:
        xy = self._c[k] + _rot(self._psi[k]) @ self._offset[foot]
        return np.array([xy[0], xy[1], z])

    def _add(self, ph: BipedPhase) -> float:
        if ph.t1 > ph.t0:
            self._phases.append(ph)
        return ph.t1

    def _build(self, feet: dict) -> None:
        p = self.params
        names = self.foot_names
        yaws = {n: self.initial_heading for n in names}
        com_xy = self.initial_com[:2].copy()
        heading = self.initial_heading

        def phase(kind, t, T, **kw):
            kw.setdefault("heading_start", heading)
            kw.setdefault("heading_end", heading)
            return BipedPhase(kind, t, t + T, footholds={n: f.copy() for n, f in feet.items()},
                              yaws=dict(yaws), **kw)

        t = self._add(phase("dwell", 0.0, p.initial_dwell_duration, zmp_start=com_xy, zmp_end=com_xy))
        zmp = com_xy
        landed = None
        for i in range(1, self.n_steps + 1):
            foot = names[(i - 1) % 2]
            stance = names[i % 2]
            k = min(i, self.n_cycles)
            target = self._foothold(foot, k, feet[foot][2])
            heading_goal = float(self._psi[k])
            zmp_stance = feet[stance][:2] + _rot(yaws[stance]) @ np.array([p.zmp_offset, 0.0])
            t = self._add(phase("double_support", t, p.double_support_duration, foot=foot, loading=landed,
                                step=i - 1, cycle=k, zmp_start=zmp, zmp_end=zmp_stance,
                                heading_end=0.5 * (heading + heading_goal)))
            heading_mid = 0.5 * (heading + heading_goal)
            t = self._add(phase("swing", t, p.single_support_duration, foot=foot, step=i - 1, cycle=k,
                                foot_start=feet[foot].copy(), foot_end=target.copy(),
                                traj_duration=p.single_support_duration, zmp_start=zmp_stance,
                                zmp_end=zmp_stance, yaw_start=yaws[foot], yaw_end=heading_goal,
                                heading_start=heading_mid, heading_end=heading_goal))
            feet[foot] = target
            yaws[foot] = heading_goal
            heading = heading_goal
            zmp, landed = zmp_stance, foot
        if self.n_steps:  # back to standing as at the start: the CoM where it was from the feet
            middle = (0.5 * (feet[names[0]][:2] + feet[names[1]][:2])
                      + _rot(heading - self.initial_heading) @ self._com_offset)
            t = self._add(phase("double_support", t, p.double_support_duration, loading=landed,
                                zmp_start=zmp, zmp_end=middle))
            zmp = middle
        self._add(phase("dwell", t, max(p.final_dwell_duration, 1e-3), zmp_start=zmp, zmp_end=zmp))

    def _plan_com(self, t0: float = 0.0, x0: Optional[np.ndarray] = None) -> None:
        """The CoM plan from ``t0`` (state ``x0`` (3, 2), default the initial CoM at rest) to
        the plan's end, for the ZMP reference of the phases; earlier plans still answer before
        ``t0``."""
        p = self.params
        dt = p.sample_time
        n = max(1, int(math.ceil((self.duration - t0) / dt - 1e-9)))
        zmp = np.array([self.zmp_reference(t0 + k * dt) for k in range(n + 1)])
        if x0 is None:
            x0 = np.zeros((3, 2))
            x0[0] = self.initial_com[:2]
        height = float(self.initial_com[2] if p.pendulum_height is None else p.pendulum_height)
        if not height > 0.0:
            raise ValueError(f"the CoM must be above the ground (height {height})")
        self._height = height
        plan = plan_com(zmp, x0, dt, height, p.preview_time, r=p.jerk_weight, t0=t0)
        self._com_plans = [c for c in getattr(self, "_com_plans", []) if c.t0 < t0] + [plan]
