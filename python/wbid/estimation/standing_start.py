"""Where an estimate starts on a real robot: powered on standing still, with no pose given."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

__all__ = ["standing_state"]


def standing_state(estimator, q_joints, dq_joints, accel) -> tuple[np.ndarray, np.ndarray]:
    """The start (q, v) of the odometry frame for a robot standing still on flat ground: roll and
    pitch from the specific force ``accel`` (IMU frame: gravity alone at rest), yaw 0, the base
    above the origin so that the feet's mean centre is the foot radius above z = 0, at rest (base
    twist 0, the joints' measured ``dq_joints``). ``estimator``: a :class:`BaseEstimator` (its
    leg kinematics and foot radius). Raises ValueError when ``accel`` holds no gravity."""
    f = np.asarray(accel, dtype=float)
    if not (np.all(np.isfinite(f)) and np.linalg.norm(f) > 1.0):
        raise ValueError("the first IMU sample has no gravity in it: cannot level the estimate")
    f = f / np.linalg.norm(f)  # Rᵀ e_z at rest
    roll, pitch = math.atan2(f[1], f[2]), math.atan2(-f[0], math.hypot(f[1], f[2]))
    R = pin.rpy.rpyToMatrix(roll, pitch, 0.0)
    qj = np.asarray(q_joints, dtype=float)
    estimator.kin.update(qj)  # the feet in the base frame
    z = float(np.mean((estimator.kin.positions @ R.T)[:, 2]))
    q = np.concatenate([[0.0, 0.0, estimator.params.foot_radius - z], pin.Quaternion(R).coeffs(), qj])
    v = np.concatenate([np.zeros(6), np.asarray(dq_joints, dtype=float)])
    return q, v
