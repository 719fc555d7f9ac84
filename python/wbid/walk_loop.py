"""Pieces of the walk's simulation loop (:func:`wbid.walk.run_walk`) that are not the loop itself:
the command path from the controller to the plant (control rate, latency), the per-tick record
of the plant's truth, the CoM height offset profile, the progress bar."""

from __future__ import annotations

from collections import deque
from typing import Callable, Optional

import numpy as np

__all__ = ["CommandPath", "tick_row", "com_offset_profile", "progress_bar"]


class CommandPath:
    """Controller → robot: the controller runs every ``period`` ticks (``control_rate`` Hz, its
    torques held in between) and its torques arrive ``delay`` ticks later (``latency`` s; the
    first command is sent until then)."""

    def __init__(self, dt: float, control_rate: Optional[float] = None, latency: float = 0.0):
        self.period = max(1, int(round(1.0 / (control_rate * dt)))) if control_rate is not None else 1
        self.delay = int(round(latency / dt))
        self._pending: deque = deque()

    def due(self, tick: int) -> bool:
        """Whether the controller runs at this tick."""
        return tick % self.period == 0

    def send(self, command: np.ndarray) -> np.ndarray:
        """The torques that reach the robot this tick, given the controller's latest ``command``."""
        self._pending.append(command)
        return self._pending.popleft() if len(self._pending) > self.delay else self._pending[0]


def tick_row(wc, ref, q_true, com_ref, tau, sol) -> dict:
    """What one tick records of the controller (:class:`wbid.walk_metrics.WalkMetrics` inputs and
    log channels): the plant's base (``q_true``), the references, the controller's forces and
    torques. The plant's CoM, feet and contacts come after ``sim.step`` (:func:`plant_row`)."""
    feet = wc.feet
    # every swinging foot's task reference (planner + lift-off offset; NaN: not swinging)
    swing_refs = np.full((len(feet), 3), np.nan)
    for j, f in enumerate(feet):
        if wc.in_swing(f) and (f == ref.swing_foot or (ref.swings is not None and f in ref.swings)):
            swing_refs[j] = wc.swing_tasks[f].position_reference
    cf = wc.ctrl.contact_forces() if sol.has_command else {}
    from .sim.conversions import base_rpy  # here: importing wbid.sim loads MuJoCo

    return dict(
        t=ref.t, com_ref=np.array(com_ref), base_pos=q_true[:3].copy(), base_rpy=base_rpy(q_true),
        swing_refs=swing_refs,
        swing_ref=(swing_refs[feet.index(ref.swing_foot)] if ref.swing_foot is not None
                   else np.full(3, np.nan)),
        swing_foot=feet.index(ref.swing_foot) if ref.swing_foot is not None else -1,
        stance=np.array([f in ref.stance for f in feet]),
        load=np.array([ref.load[f] for f in feet]),
        ctrl_forces=np.array([cf.get(f, np.zeros(3))[:3] for f in feet]),  # a sole's: its wrench's force
        tau=tau, qp_ok=bool(sol.ok), step_time=float(sol.timings.total),
    )


def plant_row(sim, feet) -> dict:
    """MuJoCo's CoM, feet, foot angular velocities and contacts of the state the controller used
    this tick, read after ``sim.step``: mj_step computes them (and the contact forces under this
    tick's torques) before it integrates, so before the step they are still the last tick's."""
    contacts = sim.foot_contacts()
    positions = sim.foot_positions()
    return dict(
        com=np.array(sim.data.subtree_com[sim.base_body]),
        feet=np.array([positions[f] for f in feet]),
        foot_omega=sim.foot_angular_velocities(),
        contact=np.array([contacts[f][0] for f in feet]),
        forces=np.array([contacts[f][1] for f in feet]),
    )


def com_offset_profile(dz: float, duration: float) -> Callable:
    """``offset(t)`` -> (pos, vel, acc) of a CoM height offset ``dz`` reached smoothly (quintic)
    over ``duration`` s (the initial dwell), or None when ``dz`` is 0."""
    duration = max(duration, 1e-3)

    def offset(t):
        if dz == 0.0:
            return None
        from .gait import quintic

        p, v, a = quintic(0.0, dz, duration, min(max(t, 0.0), duration))
        e = np.array([0.0, 0.0, 1.0])
        return e * float(p), e * float(v), e * float(a)

    return offset


def progress_bar(enabled: bool, total: int, name: str):
    """A tqdm bar (None when disabled or tqdm is missing)."""
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=total, desc=f"{name} walk", unit="tick", mininterval=0.5, smoothing=0.05)
