"""Shared set-ups for the controller tests: robots from example-robot-data, and Pinocchio
(the independent reference) built from the same URDF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import wbid
from wbid.loading import MODELS, robots_dir

HYQ_FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]


def pin_model(name: str) -> pin.Model:
    urdf, _, free = MODELS[name]
    path = str(robots_dir() / urdf)
    return pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if free else pin.buildModelFromUrdf(path)


def settings(formulation="reduced", solver="eiquadprog", acc_reg=1e-6, force_reg=1e-7, torque_limits=True,
             eliminate_contacts=True):
    s = wbid.ControllerSettings()
    s.eliminate_contacts = eliminate_contacts
    s.formulation = wbid.FormulationType.Full if formulation == "full" else wbid.FormulationType.Reduced
    s.solver = solver
    s.acceleration_regularization = acc_reg
    s.force_regularization = force_reg
    s.torque_limits = torque_limits
    return s


def hyq_standing(formulation="reduced", solver="eiquadprog", n_feet=4, force_reg=1e-7, **kw):
    """HyQ with CoM, trunk orientation and posture tasks and point contacts at the feet."""
    robot = wbid.load_robot("hyq")
    ctrl = wbid.Controller(robot, settings(formulation, solver, force_reg=force_reg, **kw))
    q = robot.reference_configuration("standing")
    com = wbid.CoMTask(weight=1.0, kp=100.0, kd=20.0)
    trunk = wbid.FrameTask(robot, "trunk", weight=0.5, type=wbid.FrameTaskType.Orientation, kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=1e-2, kp=10.0, kd=6.0)
    posture.set_reference_from_configuration(q)
    trunk.set_reference(np.zeros(3), np.eye(3))
    for t in (com, trunk, posture):
        ctrl.add_task(t)
    for foot in HYQ_FEET[:n_feet]:
        ctrl.add_contact(wbid.PointContact(robot, foot, mu=0.7))
    ctrl.update(q, np.zeros(robot.nv))
    com.set_reference(ctrl.state.com)
    return robot, ctrl, q, com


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
