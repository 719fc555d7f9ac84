"""Shared helpers for the simulator tests (random states, standing feed-forward)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def random_state(model, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random q (joints uniform within limits, random base pose) and v (normal, std 1)."""
    q = np.empty(model.nq)
    q[0:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    q[7:] = rng.uniform(lo, hi)
    v = rng.normal(size=model.nv)
    return q, v


def foot_jacobians(model, data, q, feet) -> np.ndarray:
    """Stacked 3-row linear foot Jacobians (LOCAL_WORLD_ALIGNED), (3 * len(feet), nv)."""
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    rows = [
        pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL_WORLD_ALIGNED)[:3]
        for f in feet
    ]
    return np.vstack(rows)


def standing_feedforward(model, q, feet) -> tuple[np.ndarray, np.ndarray]:
    """Contact-consistent gravity compensation at q (v = 0): the minimum-norm foot forces f
    balancing the base, and tau_ff = g_j - J_j^T f. Returns (tau_ff, f stacked per foot)."""
    data = model.createData()
    g = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
    J = foot_jacobians(model, data, q, feet)
    f = np.linalg.pinv(J[:, :6].T) @ g[:6]
    tau = g[6:] - J[:, 6:].T @ f
    return tau, f
