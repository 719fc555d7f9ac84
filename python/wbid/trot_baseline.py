"""The mapping a dynamic gait uses without a whole-body QP, for the side by side with wbid
(issue 13): what Quadruped-PyMPC does below its MPC. A stance leg sends τ = −J_legᵀ f_mpc (the
MPC's force pushed into the ground through the leg's Jacobian), a swing leg the operational-space
PD τ = J_legᵀ Λ (a_ref + Kp e + Kd ė) (Λ the foot's inertia through that leg, the same gains as
wbid's swing tasks); both add the leg's own bias forces (gravity, Coriolis). No base task, no
friction cone, no torque limit but the clip: the MPC alone keeps the base.

:class:`ForceMappingController` has :class:`~wbid.walk_controller.WalkController`'s interface, so
:func:`wbid.walk.run_walk` runs it as ``controller_factory`` on the same plan, MPC and simulator
(with :data:`BASELINE_OVERRIDES` in the gait's parameters).
"""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np

from .walk_controller import WalkController

__all__ = ["BASELINE_OVERRIDES", "ForceMappingController"]

#: The plan's changes for the baseline: no waiting for a late foot (Quadruped-PyMPC has none). Its
#: swing PD lags, so half its feet arrive > 1 cm short of the ground when their stance begins
#: (28 of 56 stances, Go2 at 1 m/s); holding them in the air, the MPC's other feet carrying the
#: load, made it fall within 2 m.
BASELINE_OVERRIDES = {"max_late": 0.0}


class ForceMappingController(WalkController):
    """τ = −Jᵀ f on stance legs, a Jacobian-transpose swing PD on swing legs (module docstring).
    Built and started as a :class:`WalkController` (whose contacts and tasks it only uses to hold
    the references); :meth:`step` solves no QP."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        import wbid

        self._axes = wbid.Axes.World
        self._ref = None

    def set_reference(self, ref, com_offset=None) -> None:
        super().set_reference(ref, com_offset)
        self._ref = ref

    @staticmethod
    def _leg_columns(J: np.ndarray) -> np.ndarray:
        """The joints (velocity indices) that move the foot: its Jacobian's non-zero joint columns."""
        return np.flatnonzero(np.abs(J[:, 6:]).sum(axis=0) > 0) + 6

    def step(self, q: np.ndarray, v: np.ndarray):
        w0 = time.perf_counter()
        self.ctrl.update(q, v)
        st = self.ctrl.state
        M, h = np.asarray(st.M), np.asarray(st.h)
        v = np.asarray(v)
        tau_v = np.zeros(self.robot.nv)
        ref, g = self._ref, self.gains
        for f, fid in self.foot_ids.items():
            J = np.asarray(st.frame_jacobian(fid, self._axes))[:3]
            cols = self._leg_columns(J)
            Jl = J[:, cols]
            if ref is not None and f in ref.stance:
                force = (ref.forces or {}).get(f)
                tau_v[cols] = (-Jl.T @ force if force is not None else 0.0) + h[cols]
            elif ref is not None and ref.swings is not None and f in ref.swings:
                p_ref, v_ref, a_ref = ref.swings[f]
                e = p_ref - np.asarray(st.frame_position(fid))
                de = v_ref - J @ v
                Ml = M[np.ix_(cols, cols)]
                lam = np.linalg.inv(Jl @ np.linalg.solve(Ml, Jl.T))
                tau_v[cols] = Jl.T @ (lam @ (a_ref + g.kp_swing * e + g.kd_swing * de)) + h[cols]
        tau = np.clip(tau_v[6:], -self.effort_limit, self.effort_limit)
        self.tau_prev = tau
        elapsed = 1e6 * (time.perf_counter() - w0)
        sol = SimpleNamespace(ok=True, has_command=False, status=None, qdd=np.zeros(self.robot.nv),
                              timings=SimpleNamespace(total=elapsed, solve=0.0))
        self.solution = sol
        return tau.copy(), sol
