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
