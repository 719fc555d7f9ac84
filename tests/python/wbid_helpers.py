"""Shared set-ups for the controller tests: robots from example-robot-data, and Pinocchio
(the independent reference) built from the same URDF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import wbid
from wbid import problems
from wbid.loading import MODELS, robots_dir
from wbid.problems import HYQ_FEET  # noqa: F401


def pin_model(name: str) -> pin.Model:
    urdf, _, free = MODELS[name]
    path = str(robots_dir() / urdf)
    return pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if free else pin.buildModelFromUrdf(path)


def settings(formulation="reduced", solver="eiquadprog", acc_reg=1e-6, force_reg=0.05, torque_limits=True,
             eliminate_contacts=True):
    return problems.settings(formulation, solver, acceleration_regularization=acc_reg,
                             force_regularization=force_reg, torque_limits=torque_limits,
                             eliminate_contacts=eliminate_contacts)


def hyq_standing(formulation="reduced", solver="eiquadprog", n_feet=4, force_reg=0.05, **kw):
    """HyQ with CoM, trunk orientation and posture tasks and point contacts at the feet."""
    return problems.hyq_standing(formulation, solver, n_feet, force_regularization=force_reg,
                                 **{_FIELDS.get(k, k): v for k, v in kw.items()})


_FIELDS = {"acc_reg": "acceleration_regularization"}


def random_hyq_state(robot, rng, q0, joint_spread=0.2, vel_spread=0.5):
    q = q0.copy()
    q[7:] += joint_spread * rng.uniform(-1, 1, robot.nq - 7)
    axis = rng.normal(size=3)
    quat = pin.Quaternion(pin.AngleAxis(0.1 * rng.uniform(-1, 1), axis / np.linalg.norm(axis)))
    q[3:7] = quat.coeffs()  # x, y, z, w
    v = vel_spread * rng.uniform(-1, 1, robot.nv)
    return q, v


def pin_dynamics(model: pin.Model, q, v):
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    return data, M, h


def frame_jacobian(model, data, frame):
    fid = model.getFrameId(frame)
    return pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)


def frame_drift(model, data, frame):
    fid = model.getFrameId(frame)
    return pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
