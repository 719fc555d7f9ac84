"""A dynamic gait driven by a velocity command (a joystick, a ROS ``Twist``), for as long as it runs.

:class:`CommandedTrot` is a :class:`~wbid.gait.trot.TrotPlanner` whose base path is not planned
ahead: the commanded body velocity (forward, lateral, yaw rate) is followed with bounded
accelerations and integrated as time goes (on the planner's 1 ms grid), and what the MPC's horizon
and the footholds ask of the future is the present motion continued (constant body velocity and
yaw rate, in closed form). The gait starts after the initial dwell and goes on — trotting in place
while the command is zero — until the program stops.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from .trot import _GRID, TrotParams, TrotPlanner, _rot

__all__ = ["CommandedTrot"]


def _arc(psi: float, rate: float, tau: float) -> np.ndarray:
    """∫₀^τ R(ψ + ω s) ds (2×2): the displacement of a constant body velocity under a turn."""
    if abs(rate) * tau < 1e-9:
        return _rot(psi) * tau
    s = (math.sin(psi + rate * tau) - math.sin(psi)) / rate
    c = (math.cos(psi) - math.cos(psi + rate * tau)) / rate
    return np.array([[s, -c], [c, s]])


class CommandedTrot(TrotPlanner):
    """A trot (pace, bound) that follows :meth:`command` (see the module docstring).

    Args (beyond :class:`~wbid.gait.trot.TrotPlanner`'s; ``params.speed`` / ``lateral_speed`` /
    ``yaw_rate`` / ``distance`` / ``duration`` are ignored):
        max_speed: largest |forward speed| followed (m/s).
        max_lateral_speed: largest |lateral speed| (m/s).
        max_yaw_rate: largest |yaw rate| (rad/s).
        max_acceleration: the body velocity's rate of change toward the command (m/s²).
        max_yaw_acceleration: the yaw rate's (rad/s²).

    Attributes: ``clipped`` (commands clipped so far).
    """

    def __init__(self, foot_names: Sequence[str], initial_feet: dict, initial_com: Sequence[float],
                 params: Optional[TrotParams] = None, initial_heading: float = 0.0, gravity: float = 9.81,
                 max_speed: float = 1.0, max_lateral_speed: float = 0.3, max_yaw_rate: float = 1.0,
                 max_acceleration: float = 1.0, max_yaw_acceleration: float = 2.0):
        limits = (max_speed, max_lateral_speed, max_yaw_rate, max_acceleration, max_yaw_acceleration)
        if not all(math.isfinite(x) and x >= 0 for x in limits):
            raise ValueError("the command's limits must be finite and >= 0")
        self.max_command = np.array(limits[:3], dtype=float)
        self.max_acceleration, self.max_yaw_acceleration = float(max_acceleration), float(max_yaw_acceleration)
        self._command = np.zeros(3)  # forward, lateral (body frame, m/s), yaw rate (rad/s)
        self.clipped = 0
        super().__init__(foot_names, initial_feet, initial_com, params, initial_heading, gravity)

    # ------------------------------------------------------------------ the command
    def command(self, speed: float, lateral_speed: float = 0.0, yaw_rate: float = 0.0) -> tuple:
        """Set the body velocity to follow; returns it as followed (clipped; non-finite values
        raise ValueError)."""
        c = np.array([speed, lateral_speed, yaw_rate], dtype=float)
        if not np.all(np.isfinite(c)):
            raise ValueError(f"a command must be finite, got {tuple(c)}")
        clipped = np.clip(c, -self.max_command, self.max_command)
        self.clipped += bool(np.any(clipped != c))
        self._command = clipped
        return tuple(float(x) for x in clipped)

    # ------------------------------------------------------------------ the path, as time goes
    def _timeline(self) -> None:
        self.t_go = self.params.initial_dwell_duration
        self.ramp = self.cruise = math.inf
        self.t_stop = self.duration = math.inf

    def _integrate(self) -> None:
        self._now = 0.0
        self._p = self.com0[:2].copy()
        self._vb = np.zeros(2)  # body-frame velocity
        self._psi, self._rate = self.heading0, 0.0
        self._acc, self._yaw_acc = np.zeros(2), 0.0
        self._distance = 0.0

    def _advance(self, t: float) -> None:
        """Integrate the followed command up to ``t`` (semi-implicit Euler on the 1 ms grid)."""
        dv, dw = self.max_acceleration * _GRID, self.max_yaw_acceleration * _GRID
        while self._now + _GRID <= t + 1e-12:
            moving = self._now >= self.t_go
            target = self._command if moving else np.zeros(3)
            vb = self._vb + np.clip(target[:2] - self._vb, -dv, dv)
            rate = self._rate + float(np.clip(target[2] - self._rate, -dw, dw))
            v_old = _rot(self._psi) @ self._vb
            self._psi += rate * _GRID
            v = _rot(self._psi) @ vb
            self._acc, self._yaw_acc = (v - v_old) / _GRID, (rate - self._rate) / _GRID
            self._p = self._p + v * _GRID
            self._distance += float(np.linalg.norm(v)) * _GRID
            self._vb, self._rate = vb, rate
            self._now += _GRID

    def base_reference(self, t: float):
        """(CoM position, velocity, acceleration (3 each, world), heading, its rate and
        acceleration): now the integrated path; ahead, the present motion continued."""
        tau = max(0.0, float(t) - self._now)
        psi = self._psi + self._rate * tau
        pos = self._p + _arc(self._psi, self._rate, tau) @ self._vb
        vel = _rot(psi) @ self._vb
        if tau == 0.0:
            acc, yaw_acc = self._acc, self._yaw_acc
        else:  # a constant turn: the centripetal term only
            acc, yaw_acc = self._rate * np.array([-vel[1], vel[0]]), 0.0
        z = self.com0[2]
        return (np.r_[pos, z], np.r_[vel, 0.0], np.r_[acc, 0.0], float(psi), float(self._rate), float(yaw_acc))

    def observe(self, t: float, com, com_vel, yaw: float, feet: dict, contacts: Optional[dict] = None) -> None:
        self._advance(t)
        super().observe(t, com, com_vel, yaw, feet, contacts)

    def reference(self, t: float):
        self._advance(t)
        return super().reference(t)

    @property
    def planned_distance(self) -> float:
        """The length of the path so far (m)."""
        return self._distance

    def planned_chord(self) -> np.ndarray:
        """The base displacement planned so far (2, world)."""
        return self._p - self.com0[:2]
