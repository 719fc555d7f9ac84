"""The relaxed problem solved when the hard one has none (wbid.RelaxationSettings): what gives, in
which order, and what always holds — checked with Pinocchio's dynamics and Jacobians."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import wbid
from wbid import problems
from wbid.problems import HYQ_FEET

from wbid_helpers import pin_model


def dynamics_residual(model, ctrl, q, v, sol):
    """|M q̈ + h − Sᵀτ − Σ J_iᵀ f_i| from Pinocchio (the dynamics are hard in every case)."""
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    gen = M @ sol.qdd + h
    gen[6:] -= sol.tau
    for i, foot in enumerate(ctrl.contact_names):
        J = pin.getFrameJacobian(model, data, model.getFrameId(foot), pin.LOCAL_WORLD_ALIGNED)[:3]
        gen -= J.T @ sol.f[3 * i:3 * i + 3]
    return float(np.abs(gen).max())


def foot_accelerations(model, q, v, qdd, feet=HYQ_FEET):
    """Largest |J q̈ + J̇ q̇| of the feet (m/s², Pinocchio's classical acceleration)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q, v, qdd)
    pin.updateFramePlacements(model, data)
    return max(float(np.abs(pin.getFrameClassicalAcceleration(
        model, data, model.getFrameId(f), pin.LOCAL_WORLD_ALIGNED).linear).max()) for f in feet)


def test_contacts_give_when_the_forces_cannot_be_met():
    model = pin_model("hyq")
    robot, ctrl, q, com = problems.hyq_standing("reduced", "eiquadprog", 4)
    v = np.zeros(robot.nv)
    for f in HYQ_FEET:
        ctrl.contact(f).set_normal_force_bounds(1e5, 2e5)  # 100 kN per foot: not with 150 N m
    sol = ctrl.step(q, v)
    assert sol.status == wbid.SolveStatus.Relaxed and sol.has_command and not sol.ok, sol.message
    assert "infeasible" in sol.message
    assert np.abs(sol.tau).max() <= 150.0 * (1 + 1e-6)  # torque limits: hard
    assert np.all(sol.f.reshape(-1, 3)[:, 2] >= 1e5 - 1e-3)  # force bounds and cones: hard
    assert dynamics_residual(model, ctrl, q, v, sol) <= 1e-6 * 1e5
    assert foot_accelerations(model, q, v, sol.qdd) > 100.0  # what gave: the feet accelerate


def test_joint_limits_give_before_the_contacts():
    """Conflicting joint limits (|q̈| <= 1 rad/s² allowed, a knee 0.01 rad beyond its position
    limit, which asks q̈ <= −200 rad/s² over dt = 0.01 s): the joint-limit rows give — the robot
    keeps doing what its tasks ask — and the feet stay still."""
    model = pin_model("hyq")
    limits = wbid.JointLimitSettings(acceleration=True, position=True)
    robot, ctrl, q, com = problems.hyq_standing("reduced", "eiquadprog", 4, joint_limits=limits)
    ctrl.joint_limits.set_acceleration_limit(np.full(12, 1.0))
    q = q.copy()
    v = np.zeros(robot.nv)
    q[7 + 2] = robot.upper_position_limit[2] + 0.01
    sol = ctrl.step(q, v)
    assert sol.status == wbid.SolveStatus.Relaxed, sol.message
    assert np.abs(sol.qdd[6:]).max() < 5.0  # far from the −100 halfway point: the rows gave
    assert foot_accelerations(model, q, v, sol.qdd) <= 1e-3
    assert dynamics_residual(model, ctrl, q, v, sol) <= 1e-6


def test_damping_mode_when_even_the_relaxed_problem_fails():
    robot, ctrl, q, com = problems.hyq_standing("reduced", "eiquadprog", 4,
                                                relaxation=_relaxation(contact_weight=1e300))
    for f in HYQ_FEET:
        ctrl.contact(f).set_normal_force_bounds(1e5, 2e5)
    v = np.zeros(robot.nv)
    v[6:] = np.linspace(-2, 2, 12)
    sol = ctrl.step(q, v)
    assert sol.status == wbid.SolveStatus.Damping and sol.has_command, sol.message
    np.testing.assert_allclose(sol.tau, -1.0 * v[6:])  # default damping 1 N m s/rad
    assert np.all(sol.qdd == 0) and np.all(sol.f == 0)


def test_relaxation_can_be_disabled():
    robot, ctrl, q, com = problems.hyq_standing("reduced", "eiquadprog", 4, relaxation=_relaxation(enabled=False))
    for f in HYQ_FEET:
        ctrl.contact(f).set_normal_force_bounds(1e5, 2e5)
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.status == wbid.SolveStatus.Infeasible and not sol.has_command
    assert np.all(sol.tau == 0)


def _relaxation(**fields):
    s = wbid.RelaxationSettings()
    for k, val in fields.items():
        setattr(s, k, val)
    return s
