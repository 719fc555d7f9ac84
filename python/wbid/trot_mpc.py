"""The convex MPC above the whole-body controller of a dynamic gait (issue 13): every
``replan_period`` s it plans the stance feet's forces over its horizon (:class:`wbid.ConvexMpc`, the
single-rigid-body model) from the controller's state towards the :class:`~wbid.gait.TrotPlanner`'s
base reference; between solves the plan's force of the current horizon step is sent, and the
:class:`~wbid.walk_controller.WalkController` tracks it with a force task per stance foot.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional

import numpy as np

if TYPE_CHECKING:  # (the planner is numpy only; no import cycle at run time)
    from .gait.trot import TrotPlanner

__all__ = ["MpcParams", "TrotMpc", "base_state", "single_body_inertia"]


@dataclass
class MpcParams:
    """The MPC's horizon (steps of ``dt`` s), re-planning period ``replan_period`` (s), weights of the state
    [roll, pitch, yaw, x, y, z, ω (3), v (3)] and of the forces (N⁻²), the QP backend."""

    horizon: int = 10
    dt: float = 0.03
    replan_period: float = 0.01
    state_weights: tuple = (1.0, 1.0, 10.0, 50.0, 50.0, 100.0, 0.1, 0.1, 0.5, 2.0, 2.0, 2.0)
    force_weight: float = 1e-5
    solver: str = "daqp"
    max_normal_force: Optional[float] = None  # N per foot (default 2 m g)


def base_state(wc) -> tuple:
    """(CoM, CoM velocity, feet {foot: (3,)}, trunk rotation (3x3), trunk angular velocity (3,
    world)) as a :class:`~wbid.walk_controller.WalkController` last saw them."""
    st = wc.ctrl.state
    feet = {f: np.array(st.frame_position(i)) for f, i in wc.foot_ids.items()}
    import wbid

    omega = np.asarray(st.frame_jacobian(wc.trunk_id, wbid.Axes.World))[3:] @ np.asarray(st.v)
    return np.array(st.com), np.array(st.com_velocity), feet, np.array(st.frame_rotation(wc.trunk_id)), omega


def single_body_inertia(wc) -> np.ndarray:
    """The robot's composite inertia about its CoM in the trunk's axes (3x3) at the controller's
    state: the angular block of the centroidal map (angular momentum per base angular velocity)."""
    st = wc.ctrl.state
    R = np.array(st.frame_rotation(wc.trunk_id))
    block = np.asarray(st.centroidal_map)[3:, 3:6]  # world momentum per local base rate: I_world R
    inertia = R.T @ block
    return 0.5 * (inertia + inertia.T)


def _rpy(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (ZYX) of a rotation matrix."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1.0, min(1.0, R[2, 0]))),
                     math.atan2(R[1, 0], R[0, 0])])


class TrotMpc:
    """The MPC stage of a :class:`~wbid.gait.TrotPlanner`'s walk: :meth:`observe` (the state, every
    tick, before the planner's reference), :meth:`plan` (the reference with its ``forces``).

    Args:
        planner: the :class:`~wbid.gait.TrotPlanner`.
        mass: the robot's (kg); inertia: its composite inertia about the CoM, trunk axes (3x3).
        mu: the feet's friction coefficient (the MPC's pyramids).
        params: :class:`MpcParams`.
    """

    def __init__(self, planner: "TrotPlanner", mass: float, inertia: np.ndarray, mu: float,
                 params: Optional[MpcParams] = None):
        import wbid

        self.planner = planner
        self.params = p = params or MpcParams()
        s = wbid.ConvexMpcSettings()
        s.horizon, s.dt, s.mass, s.inertia = int(p.horizon), float(p.dt), float(mass), np.asarray(inertia, float)
        s.mu = float(mu)
        s.max_normal_force = float(p.max_normal_force) if p.max_normal_force is not None else 2.0 * mass * 9.81
        s.state_weights = np.asarray(p.state_weights, float)
        s.force_weight = float(p.force_weight)
        s.solver = p.solver
        self.settings = s
        self.mpc = wbid.ConvexMpc(len(planner.feet), s)
        self._x_ref = np.zeros((12, s.horizon))
        self._feet = np.zeros((3, len(planner.feet)))
        self._t_solve: Optional[float] = None
        self._state = None
        self.failures = 0
        self.solves = 0
        self.solve_times: list = []  # µs: the call (build + QP, wall)
        self.qp_times: list = []  # µs: the QP's solve alone

    def observe(self, t: float, com, com_vel, feet: dict, rotation, omega, contacts: Optional[dict] = None) -> None:
        """The controller's state at ``t`` (and the feet's contacts, for late touchdowns); the
        planner re-aims its footholds from it."""
        rpy = _rpy(np.asarray(rotation))
        self._state = (np.asarray(com, float), np.asarray(com_vel, float), feet, rpy, np.asarray(omega, float))
        self.planner.observe(t, com, com_vel, rpy[2], feet, contacts)

    def due(self, t: float) -> bool:
        return self._t_solve is None or t - self._t_solve >= self.params.replan_period - 1e-9

    def plan(self, t: float, ref):
        """``ref`` with the planned forces of its stance feet (re-planned when due; the last
        plan's otherwise, or none before the first success)."""
        if self._state is not None and self.due(t):
            self._solve(t)
        if self._t_solve is None:
            return ref
        k = min(int((t - self._t_solve) / self.settings.dt + 1e-9), self.settings.horizon - 1)
        u = np.asarray(self.mpc.forces)[:, k]
        forces = {f: u[3 * i:3 * i + 3].copy() for i, f in enumerate(self.planner.feet) if f in ref.stance}
        return dataclasses.replace(ref, forces=forces)

    def _solve(self, t: float) -> None:
        com, com_vel, feet, rpy, omega = self._state
        pl, s = self.planner, self.settings
        x0 = np.concatenate([rpy, com, omega, com_vel])
        for k in range(s.horizon):
            pos, vel, _, psi, rate, _ = pl.base_reference(t + (k + 1) * s.dt)
            self._x_ref[:, k] = (0.0, 0.0, psi, *pos, 0.0, 0.0, rate, *vel)
        # the measured yaw near the reference's (no 2π jumps)
        x0[2] = self._x_ref[2, 0] + math.remainder(x0[2] - self._x_ref[2, 0], 2.0 * math.pi)
        for i, f in enumerate(pl.feet):  # a swinging foot will land at its foothold
            self._feet[:, i] = feet[f] if pl.in_stance(f, t) else pl.foothold(f)
        table = pl.contact_table(t, s.dt, s.horizon).astype(float)
        w0 = time.perf_counter()
        ok = self.mpc.solve(x0, self._x_ref, table, self._feet)
        self.solve_times.append(1e6 * (time.perf_counter() - w0))
        self.qp_times.append(self.mpc.solve_time)
        self.solves += 1
        if ok:
            self._t_solve = t
        else:
            self.failures += 1

    def summary(self) -> dict:
        st = np.asarray(self.solve_times) if self.solve_times else np.array([np.nan])
        qp = np.asarray(self.qp_times) if self.qp_times else np.array([np.nan])
        return {"mpc_solves": self.solves, "mpc_failures": self.failures,
                "mpc_time_median_us": float(np.median(st)), "mpc_time_p99_us": float(np.percentile(st, 99)),
                "mpc_qp_median_us": float(np.median(qp)), "mpc_qp_p99_us": float(np.percentile(qp, 99))}
