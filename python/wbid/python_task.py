"""Tasks and constraints written in Python from an error and its Jacobian, as in pink and mink.

Subclass :class:`PythonTask` (a cost) or :class:`PythonConstraint` (hard rows) and give two
methods, ``error(state)`` (e(q), dim values) and ``jacobian(state)`` (J = ∂e/∂q, dim x nv, on the
tangent space: the columns follow v); the base class turns them into rows at the acceleration
level:

- **equality** rows drive e to zero: J q̈ + J̇ q̇ = −kp e − kd J q̇ (a task's cost, weighted like
  any task or a level of its own with ``priority``; for a constraint, hard rows);
- **bounds** (``lower`` and/or ``upper`` given) keep lower <= e <= upper where e will be after
  ``horizon`` seconds: lower <= e + h J q̇ + h²/2 (J q̈ + J̇ q̇) <= upper (a task's band, whose
  violation is the cost: a strict level in the hierarchy; for a constraint, hard bounds).

J̇ q̇ (``drift(state)``) is computed by central finite differences of ``jacobian`` along q̇
(two evaluations at q ⊕ ±ε q̇ on a scratch :class:`wbid.RobotState`); override ``drift`` with the
analytic value when it is at hand (``state.frame_drift``, ``state.com_drift``): it is exact
and saves two model updates per tick. The bounds' horizon acts like a PD law of damping ratio
0.71: e may pass a bound by a few percent of its approach before it settles on it.

For rows that are not a function of q alone (forces, torques), derive from :class:`wbid.Task`
or :class:`wbid.Constraint` directly and define ``compute(self, state, contacts, rows)``
filling a :class:`wbid.LinearRows`.

A Python task costs a Python call per tick inside the C++ step (benchmarks/bench_python_task.py);
a controller without one is unchanged (no allocation, no Python).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ._wbid import Constraint, RobotModel, RobotState, Task

__all__ = ["PythonConstraint", "PythonTask"]


class _ErrorRows:
    """Rows from error, Jacobian and drift: what PythonTask and PythonConstraint share."""

    def _set_up(self, robot, name, dim, kp, kd, lower, upper, horizon, fd_step):
        kd = 2.0 * np.sqrt(kp) if kd is None else kd
        for what, x, positive in (("kp", kp, False), ("kd", kd, False), ("horizon", horizon, True),
                                  ("fd_step", fd_step, True)):
            if not np.isfinite(x) or x < 0 or (positive and x == 0):
                raise ValueError(f"wbid: '{name}': {what} must be finite and {'> 0' if positive else '>= 0'}, got {x}")
        self.robot, self.size = robot, int(dim)
        self.kp, self.kd, self.horizon, self.fd_step = float(kp), float(kd), float(horizon), float(fd_step)
        self.bounded = lower is not None or upper is not None
        self.lower = np.broadcast_to(np.asarray(-np.inf if lower is None else lower, float), (dim,)).copy()
        self.upper = np.broadcast_to(np.asarray(np.inf if upper is None else upper, float), (dim,)).copy()
        if np.any(np.isnan(self.lower)) or np.any(np.isnan(self.upper)) or np.any(self.lower > self.upper):
            raise ValueError(f"wbid: '{name}': bounds must be ordered, lower <= upper (no NaN)")
        self._scratch = None

    def error(self, state: RobotState) -> np.ndarray:
        """e(q): dim values (zero when the task is achieved; what the bounds apply to)."""
        raise NotImplementedError(f"{type(self).__name__}.error")

    def jacobian(self, state: RobotState) -> np.ndarray:
        """J = ∂e/∂q: dim x nv, columns along v (Pinocchio's tangent space)."""
        raise NotImplementedError(f"{type(self).__name__}.jacobian")

    def drift(self, state: RobotState) -> np.ndarray:
        """J̇ q̇ (dim values): by default, central differences of ``jacobian`` along q̇."""
        q, v = state.q, state.v
        if not np.any(v):
            return np.zeros(self.size)
        if self._scratch is None:
            self._scratch = RobotState(self.robot)
        eps, s = self.fd_step, self._scratch
        s.update(self.robot.integrate(q, eps * v), v)
        plus = np.asarray(self.jacobian(s)) @ v
        s.update(self.robot.integrate(q, -eps * v), v)
        minus = np.asarray(self.jacobian(s)) @ v
        return (plus - minus) / (2.0 * eps)

    def compute(self, state, contacts, rows) -> None:
        """Fills the rows (called by the controller once per tick)."""
        n, nv = self.size, self.robot.nv
        e = np.asarray(self.error(state), float).reshape(-1)
        J = np.asarray(self.jacobian(state), float)
        if e.shape != (n,) or J.shape != (n, nv):
            raise ValueError(f"wbid: '{self.name}': error has shape {e.shape} and jacobian "
                             f"{J.shape}, expected ({n},) and ({n}, {nv})")
        rate = J @ state.v
        drift = np.asarray(self.drift(state), float).reshape(-1)
        rows.resize(n, nv, 0, 0)
        rows.A_qdd = J
        if not self.bounded:
            rows.set_target(-self.kp * e - self.kd * rate - drift)
            return
        h = self.horizon
        scale = 2.0 / (h * h)
        rows.lower = scale * (self.lower - e - h * rate) - drift
        rows.upper = scale * (self.upper - e - h * rate) - drift


class PythonTask(_ErrorRows, Task):
    """A task (a cost) from ``error(state)`` and ``jacobian(state)`` (override both; ``drift``
    optional). With bounds it is an inequality task.

    Args:
        weight: the task's weight among the tasks of its priority level (the other arguments:
            :class:`PythonConstraint`'s, below).
    """

    def __init__(self, robot: RobotModel, name: str, dim: int, weight: float = 1.0, kp: float = 10.0,
                 kd: Optional[float] = None, lower: float | np.ndarray | None = None,
                 upper: float | np.ndarray | None = None, horizon: float = 0.05,
                 fd_step: float = 1e-6):
        Task.__init__(self, name, dim, weight, lower is not None or upper is not None)
        self._set_up(robot, name, dim, kp, kd, lower, upper, horizon, fd_step)


class PythonConstraint(_ErrorRows, Constraint):
    """Hard rows (``controller.add_constraint``) from ``error(state)`` and ``jacobian(state)``:
    bounds on e at the horizon, or, without bounds, the equality J q̈ + J̇ q̇ = −kp e − kd J q̇.
    When the hard problem has no solution the relaxation lets these rows give (slacks).

    Args:
        robot: the robot it is written for (its dimensions; the scratch state of the
            finite-difference drift).
        name: its name in the controller.
        dim: the number of rows (the size of e).
        kp: proportional gain of equality rows (1/s²).
        kd: derivative gain of equality rows (1/s; default 2 √kp, critical damping).
        lower: lower bound on e (a float or an array of dim; -inf for none): bounds, not equality.
        upper: upper bound on e (likewise; +inf for none).
        horizon: h (s) at which the bounds hold (default 0.05).
        fd_step: ε of the finite-difference drift (rad or m per unit of q̇).
    """

    def __init__(self, robot: RobotModel, name: str, dim: int, kp: float = 10.0,
                 kd: Optional[float] = None, lower: float | np.ndarray | None = None,
                 upper: float | np.ndarray | None = None, horizon: float = 0.05,
                 fd_step: float = 1e-6):
        Constraint.__init__(self, name)
        self._set_up(robot, name, dim, kp, kd, lower, upper, horizon, fd_step)
