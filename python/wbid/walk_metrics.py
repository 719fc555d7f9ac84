"""Streaming metrics of a simulated walk: updated every tick at the full rate, so the logs kept
for plots can be decimated (:mod:`wbid.walk_log`) and a long walk's memory stays bounded.

Every figure is measured on the simulator (MuJoCo's CoM, foot sites, contact forces, base pose),
not on the controller's output, except ``friction_used_max`` (the controller's forces) and the
step times. See :func:`wbid.walk.run_walk` for the meaning of each key.
"""

from __future__ import annotations

import numpy as np

from . import checks as _checks

__all__ = ["WalkMetrics", "DcmError", "VelocityError"]


class DcmError:
    """The horizontal error of the divergent component of motion ξ = c + ċ / ω (a biped walk's:
    ω = sqrt(g / h) of its plan) against the plan's, accumulated per tick."""

    def __init__(self, omega: float):
        self.omega = float(omega)
        self.n, self.max, self.sq = 0, 0.0, 0.0

    def update(self, com, com_vel, com_ref, com_vel_ref) -> None:
        e = (np.asarray(com)[:2] + np.asarray(com_vel)[:2] / self.omega
             - np.asarray(com_ref)[:2] - np.asarray(com_vel_ref)[:2] / self.omega)
        d = float(np.hypot(*e))
        self.n += 1
        self.max = max(self.max, d)
        self.sq += d * d

    def summary(self) -> dict:
        return {"dcm_err_xy_max": self.max, "dcm_err_xy_rms": float(np.sqrt(self.sq / max(self.n, 1)))}


class VelocityError:
    """A dynamic gait's velocity tracking: the horizontal CoM velocity (MuJoCo's) against the
    command, both averaged over the last gait ``period`` (the trot's own oscillation within a
    stride is not an error), over the ticks where the command is at cruise (>= 99 % of
    ``speed``); RMS and max, and the RMS as a fraction of the speed."""

    def __init__(self, period: float, dt: float, speed: float):
        self.n = max(1, int(round(period / dt)))
        self.speed = float(speed)
        self.buf = np.zeros((self.n, 2))
        self.k = 0
        self.count, self.max, self.sq, self.inst_sq = 0, 0.0, 0.0, 0.0

    def update(self, com_vel, com_vel_ref) -> None:
        e = np.asarray(com_vel, float)[:2] - np.asarray(com_vel_ref, float)[:2]
        self.buf[self.k % self.n] = e
        self.k += 1
        if self.speed <= 0 or np.hypot(*np.asarray(com_vel_ref)[:2]) < 0.99 * self.speed or self.k < self.n:
            return
        d = float(np.hypot(*self.buf.mean(axis=0)))
        self.count += 1
        self.max = max(self.max, d)
        self.sq += d * d
        self.inst_sq += float(e @ e)

    def summary(self) -> dict:
        if self.count == 0:
            return {"velocity_err_rms": None, "velocity_err_max": None, "velocity_err_fraction": None,
                    "velocity_err_instant_rms": None}
        rms = float(np.sqrt(self.sq / self.count))
        return {"velocity_err_rms": rms, "velocity_err_max": self.max, "velocity_err_fraction": rms / self.speed,
                "velocity_err_instant_rms": float(np.sqrt(self.inst_sq / self.count))}


class _Extent:
    """Running min and max of a scalar."""

    def __init__(self):
        self.lo, self.hi = np.inf, -np.inf

    def add(self, x: float) -> None:
        self.lo, self.hi = min(self.lo, x), max(self.hi, x)

    @property
    def ptp(self) -> float:
        return float(self.hi - self.lo) if self.hi >= self.lo else 0.0


class WalkMetrics:
    """Accumulates one tick at a time (:meth:`update`); :meth:`summary` gives the figures.

    Args:
        n_feet, effort_limit: the robot's; foot_radius (m), dt (s): for the rolling of a spherical
        foot; weight (N): loaded feet carry >= 5 % of it (friction ratios); torque_saturation:
        a tick is saturated when some |τ| >= this × its limit; capacity: ticks to expect (for the
        step times, kept at the full rate).
    """

    def __init__(self, n_feet: int, effort_limit: np.ndarray, foot_radius: float, dt: float,
                 weight: float, torque_saturation: float, capacity: int):
        self.nf, self.limit = n_feet, np.asarray(effort_limit, float)
        self.radius, self.dt, self.weight, self.saturation = float(foot_radius), float(dt), float(weight), torque_saturation
        self.n = 0
        self.exy_max = self.exy_sq = self.e3_max = self.e3_sq = 0.0
        self.swing_err = 0.0
        self.tau_abs = np.zeros(len(self.limit))
        self.saturated = 0
        self.jump = 0.0
        self.tau_prev = None
        self.anchor = [None] * n_feet          # stance slip: where the foot's stance began
        self.slip = np.zeros(n_feet)
        self.roll_acc = [None] * n_feet        # contact slip: accumulated sliding
        self.cslip = np.zeros(n_feet)
        self.prev = None                       # (feet, omega, on) of the last tick
        self.lost = 0
        self.friction_ctrl = self.friction_sim = 0.0
        self.step_times = np.empty(max(capacity, 1), np.float32)
        self.n_ok = 0
        self.height = _Extent()
        self.late = [_Extent(), _Extent(), _Extent()]  # z, roll, pitch after the first second
        self.t0 = None
        self.base_first = self.base_last = None

    def update(self, t, com, com_ref, base_pos, base_rpy, feet, foot_omega, swing_refs, stance, load, contact, forces, ctrl_forces, tau, qp_ok, step_time) -> None:
        self.n += 1
        e = np.asarray(com) - np.asarray(com_ref)
        exy, e3 = float(np.hypot(e[0], e[1])), float(np.linalg.norm(e))
        self.exy_max, self.e3_max = max(self.exy_max, exy), max(self.e3_max, e3)
        self.exy_sq += exy * exy
        self.e3_sq += e3 * e3
        swinging = ~np.isnan(swing_refs[:, 0])  # (n_feet, 3) swing task references, NaN: no swing
        if swinging.any():
            err = np.linalg.norm(np.asarray(feet)[swinging] - swing_refs[swinging], axis=1)
            self.swing_err = max(self.swing_err, float(err.max()))
        tau = np.asarray(tau, float)
        self.tau_abs = np.maximum(self.tau_abs, np.abs(tau))
        self.saturated += bool(_checks.saturated_fraction(tau[None], self.limit, self.saturation) > 0)
        if self.tau_prev is not None:
            self.jump = max(self.jump, float(np.abs(tau - self.tau_prev).max()))
        self.tau_prev = tau
        on = np.asarray(contact) & np.asarray(stance)
        self._slips(np.asarray(feet), np.asarray(foot_omega), on)
        self.lost += int(np.sum(np.asarray(stance) & (np.asarray(load) >= 1.0) & ~np.asarray(contact)))
        self.friction_ctrl = max(self.friction_ctrl, self._friction(ctrl_forces, stance))
        self.friction_sim = max(self.friction_sim, self._friction(forces, contact))
        if qp_ok:
            if self.n_ok == len(self.step_times):  # a longer walk than planned: grow
                self.step_times = np.concatenate([self.step_times, np.empty_like(self.step_times)])
            self.step_times[self.n_ok] = step_time
            self.n_ok += 1
        self.height.add(float(base_pos[2]))
        self.t0 = t if self.t0 is None else self.t0
        if t > self.t0 + 1.0:
            for ext, x in zip(self.late, (base_pos[2], base_rpy[0], base_rpy[1])):
                ext.add(float(x))
        self.base_first = np.array(base_pos) if self.base_first is None else self.base_first
        self.base_last = np.array(base_pos)
        self.t_last = t

    def _slips(self, feet, omega, on) -> None:
        """Stance slip (horizontal displacement since the stance contact began) and contact slip
        (the same with the rolling of the foot sphere removed: ∫ v_centre − ω × (−r e_z))."""
        for j in range(self.nf):
            if on[j]:
                if self.anchor[j] is None:
                    self.anchor[j] = feet[j, :2].copy()
                else:
                    self.slip[j] = max(self.slip[j], float(np.linalg.norm(feet[j, :2] - self.anchor[j])))
            else:
                self.anchor[j] = None
        if self.prev is not None:
            pfeet, pomega, pon = self.prev
            for j in range(self.nf):
                if pon[j] and on[j]:
                    roll = self.radius * np.array([pomega[j, 1], -pomega[j, 0]])
                    acc = np.zeros(2) if self.roll_acc[j] is None else self.roll_acc[j]
                    self.roll_acc[j] = acc + (feet[j, :2] - pfeet[j, :2]) - roll * self.dt
                    self.cslip[j] = max(self.cslip[j], float(np.linalg.norm(self.roll_acc[j])))
                else:
                    self.roll_acc[j] = None
        self.prev = (feet.copy(), omega.copy(), on.copy())

    def _friction(self, forces, on) -> float:
        f = np.asarray(forces)
        loaded = np.asarray(on) & (f[:, 2] >= 0.05 * self.weight)
        if not np.any(loaded):
            return 0.0
        return float(np.max(np.hypot(f[loaded, 0], f[loaded, 1]) / f[loaded, 2]))

    def summary(self) -> dict:
        """The figures so far (the keys of :func:`wbid.walk.run_walk`'s summary it measures)."""
        n = max(self.n, 1)
        st = self.step_times[: self.n_ok]
        ratio = self.tau_abs / self.limit if self.n else np.zeros(1)
        return {
            "com_err_xy_max": self.exy_max,
            "com_err_xy_rms": float(np.sqrt(self.exy_sq / n)),
            "com_err_3d_max": self.e3_max,
            "com_err_3d_rms": float(np.sqrt(self.e3_sq / n)),
            "swing_err_max": self.swing_err,
            "tau_ratio_max": float(np.max(ratio)),
            "tau_saturated_fraction": self.saturated / n,
            "foot_slip_max": float(self.slip.max()),
            "contact_slip_max": float(self.cslip.max()),
            "stance_contact_lost_ticks": self.lost,
            "friction_used_max": self.friction_ctrl,
            "sim_friction_used_max": self.friction_sim,
            "torque_jump_max": self.jump,
            "step_time_median_us": float(np.median(st)) if len(st) else float("nan"),
            "step_time_p99_us": float(np.percentile(st, 99)) if len(st) else float("nan"),
            "base_height_min": float(self.height.lo) if self.n else 0.0,
            "base_height_max": float(self.height.hi) if self.n else 0.0,
            "base_z_ptp": self.late[0].ptp,
            "base_roll_ptp": self.late[1].ptp,
            "base_pitch_ptp": self.late[2].ptp,
        }
