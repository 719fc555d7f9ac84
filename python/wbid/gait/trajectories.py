"""Smooth elementary trajectories used by the gait planner (pure numpy).

All functions return position / velocity / acceleration triples and clamp the
time argument to the trajectory interval, so that evaluating before the start
returns the start point at rest and evaluating after the end returns the end
point at rest.

The basic building block is the quintic "minimum-jerk" time scaling

    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,    tau = t / T in [0, 1]

which goes from 0 to 1 with zero first and second derivative at both ends.
Useful bounds (per unit of displacement D and duration T):

    max |v| = 1.875 D / T,  max |a| = (10 / sqrt(3)) D / T^2,  max |j| = 60 D / T^3
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "QUINTIC_MAX_VEL",
    "QUINTIC_MAX_ACC",
    "QUINTIC_MAX_JERK",
    "quintic_profile",
    "quintic",
    "swing_trajectory",
    "smooth_ramp",
    "QuinticSegment",
    "step_down_trajectory",
]

#: max of ds/dtau for the quintic time scaling
QUINTIC_MAX_VEL = 1.875
#: max of |d2s/dtau2| for the quintic time scaling (reached at tau = 1/2 -+ 1/(2 sqrt 3))
QUINTIC_MAX_ACC = 10.0 / np.sqrt(3.0)
#: max of |d3s/dtau3| for the quintic time scaling (reached at tau = 0 and tau = 1)
QUINTIC_MAX_JERK = 60.0


def quintic_profile(tau: float) -> tuple[float, float, float]:
    """Quintic time scaling ``s(tau)`` and its derivatives w.r.t. ``tau``.

    ``tau`` is clamped to [0, 1]. Returns ``(s, ds/dtau, d2s/dtau2)``.
    """
    tau = min(max(float(tau), 0.0), 1.0)
    t2 = tau * tau
    t3 = t2 * tau
    s = t3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = t2 * (30.0 + tau * (-60.0 + 30.0 * tau))
    dds = tau * (60.0 + tau * (-180.0 + 120.0 * tau))
    return s, ds, dds


def quintic(p0, p1, T: float, t: float):
    """Rest-to-rest quintic interpolation from ``p0`` to ``p1`` in time ``T``.

    Parameters
    ----------
    p0, p1 : array_like (scalars or vectors of the same shape)
        Start and end points.
    T : float
        Duration, must be > 0.
    t : float
        Time since the start; clamped to [0, T].

    Returns
    -------
    (p, v, a) : tuple of numpy arrays with the shape of ``p0``
        Position, velocity and acceleration. Velocity and acceleration are
        zero at both ends (and outside [0, T]).
    """
    if not T > 0.0:
        raise ValueError(f"quintic: duration must be > 0, got {T}")
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    d = p1 - p0
    s, ds, dds = quintic_profile(t / T)
    return p0 + d * s, d * (ds / T), d * (dds / (T * T))


def swing_trajectory(p0, p1, height: float, T: float, t: float):
    """Swing-foot trajectory from lift-off point ``p0`` to touchdown point ``p1``.

    * x / y: rest-to-rest quintic over the whole duration ``T``.
    * z: quintic from ``p0[2]`` up to the apex ``max(p0[2], p1[2]) + height``
      during the first half, then quintic from the apex down to ``p1[2]``
      during the second half. Both halves have zero velocity and acceleration
      at their ends, so the vertical profile is C2 (velocity and acceleration
      are continuous, and zero at lift-off, apex and touchdown).

    ``t`` is clamped to [0, T]. Returns ``(p, v, a)`` as 3-vectors.
    """
    if not T > 0.0:
        raise ValueError(f"swing_trajectory: duration must be > 0, got {T}")
    if height < 0.0:
        raise ValueError(f"swing_trajectory: height must be >= 0, got {height}")
    p0 = np.asarray(p0, dtype=float).reshape(3)
    p1 = np.asarray(p1, dtype=float).reshape(3)
    t = min(max(float(t), 0.0), T)

    pos = np.empty(3)
    vel = np.empty(3)
    acc = np.empty(3)
    pos[:2], vel[:2], acc[:2] = quintic(p0[:2], p1[:2], T, t)

    apex = max(p0[2], p1[2]) + height
    half = 0.5 * T
    if t <= half:
        z, vz, az = quintic(p0[2], apex, half, t)
    else:
        z, vz, az = quintic(apex, p1[2], half, t - half)
    pos[2], vel[2], acc[2] = z, vz, az
    return pos, vel, acc


def smooth_ramp(t: float, T: float) -> float:
    """Smooth 0 -> 1 ramp of duration ``T`` (quintic time scaling).

    Returns ``s`` in [0, 1]; ``s = 0`` for ``t <= 0``, ``s = 1`` for ``t >= T``,
    with zero slope (and zero curvature) at both ends. A non-positive ``T``
    gives a step at ``t = 0``.
    """
    if T <= 0.0:
        return 1.0 if t >= 0.0 else 0.0
    return min(max(quintic_profile(t / T)[0], 0.0), 1.0)


class QuinticSegment:
    """Quintic from ``(p0, v0, a0)`` at time ``t0`` to ``(p1, 0, 0)`` at ``t0 + T`` (vectors).

    Unlike :func:`quintic` it may start moving: a re-planned CoM reference starts from the
    measured CoM position and velocity (no jump for the PD to fight) and comes to rest at
    ``p1``. :meth:`at` clamps: before ``t0`` it is ``p0``'s polynomial start, after the end
    ``p1`` at rest.
    """

    def __init__(self, t0: float, T: float, p0, v0, a0, p1):
        if not T > 0.0:
            raise ValueError(f"QuinticSegment: duration must be > 0, got {T}")
        self.t0, self.T = float(t0), float(T)
        p0, v0, a0, p1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1))
        d = p1 - p0
        # coefficients of p0 + v0 t + a0/2 t^2 + c3 t^3 + c4 t^4 + c5 t^5 with p(T) = p1,
        # p'(T) = p''(T) = 0 (the standard closed form of the quintic boundary-value problem)
        self._c = (p0, v0, 0.5 * a0,
                   (20.0 * d - 12.0 * v0 * T - 3.0 * a0 * T**2) / (2.0 * T**3),
                   (-30.0 * d + 16.0 * v0 * T + 3.0 * a0 * T**2) / (2.0 * T**4),
                   (12.0 * d - 6.0 * v0 * T - a0 * T**2) / (2.0 * T**5))
        self.p1 = p1.copy()

    @property
    def t1(self) -> float:
        return self.t0 + self.T

    def at(self, t: float):
        """``(p, v, a)`` at time ``t`` (clamped to ``[t0, t0 + T]``; at rest after)."""
        if t >= self.t1:
            z = np.zeros_like(self.p1)
            return self.p1.copy(), z, z.copy()
        s = max(float(t) - self.t0, 0.0)
        c = self._c
        p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        v = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        a = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        return p, v, a


#: fraction of a step-down during which the foot keeps its height (moves sideways first)
STEP_DOWN_HOLD = 0.4


def step_down_trajectory(p0, p1, T: float, t: float, hold: float = STEP_DOWN_HOLD):
    """A foot put down from mid-air (a recovery step): x / y rest-to-rest quintic over ``T``;
    z held at ``p0[2]`` for ``hold · T``, then a quintic down to ``p1[2]``. Holding the height
    first keeps the foot from touching down short of ``p1`` when the foothold is moved
    outwards late (the foothold of a push recovery is re-aimed while the push lasts).
    Returns ``(p, v, a)`` as 3-vectors; ``t`` clamped to [0, T]."""
    if not T > 0.0 or not 0.0 <= hold < 1.0:
        raise ValueError(f"step_down_trajectory: need T > 0 and 0 <= hold < 1, got {T}, {hold}")
    p0 = np.asarray(p0, dtype=float).reshape(3)
    p1 = np.asarray(p1, dtype=float).reshape(3)
    t = min(max(float(t), 0.0), T)
    pos, vel, acc = np.empty(3), np.empty(3), np.empty(3)
    pos[:2], vel[:2], acc[:2] = quintic(p0[:2], p1[:2], T, t)
    z, vz, az = quintic(p0[2], p1[2], (1.0 - hold) * T, t - hold * T)
    pos[2], vel[2], acc[2] = z, vz, az
    return pos, vel, acc
