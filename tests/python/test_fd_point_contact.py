"""PointContact rows against finite differences of the contact point's world position p(q)
(fd_helpers: steps and tolerances): motion rows J q̈ = −J̇ q̇ + Kp (p_ref − p) − Kd ṗ (world axes),
the force Jacobian J_f = J (the force acts at the frame origin), the net force map I₃, no force
coupling in the motion rows."""

import numpy as np
import pytest

import wbid
import fd_helpers as fd

FRAMES = {"panda": "panda_hand_tcp", "hyq": "rh_foot", "talos": "right_sole_link"}


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_rows_against_finite_differences(name):
    r = fd.load(name)
    fid = r.frame(FRAMES[name])
    contact = wbid.PointContact(r.robot, FRAMES[name])
    state = wbid.RobotState(r.robot)
    p = fd.point_function(r, fid, np.zeros(3))
    for q, v in fd.random_states(r, seed=51):
        state.update(q, v)
        contact.compute(state)
        J = fd.jacobian_fd(p, r, q)
        fd.check(contact.motion_jacobian, J, fd.JAC_RTOL, f"{name} point J")
        fd.check(contact.motion_rhs, -fd.drift_fd(p, r, q, v), fd.DRIFT_RTOL, f"{name} point drift")
        fd.check(contact.force_jacobian, J, fd.JAC_RTOL, f"{name} point J_f")
        np.testing.assert_array_equal(contact.net_force_map, np.eye(3))
        assert not np.asarray(contact.motion_force_matrix).any()
    assert contact.motion_dim == contact.force_dim == 3


@pytest.mark.parametrize("name", ["hyq", "talos"])
def test_drift_gains(name):
    """rhs = −J̇ q̇ + kp (p_ref − p) − kd ṗ, with ṗ from the FD of p."""
    r = fd.load(name)
    fid = r.frame(FRAMES[name])
    contact = wbid.PointContact(r.robot, FRAMES[name])
    kp, kd = 50.0, 7.0
    contact.set_drift_gains(kp, kd)
    state = wbid.RobotState(r.robot)
    p = fd.point_function(r, fid, np.zeros(3))
    for q, v in fd.random_states(r, seed=52):
        p_ref = p(q) + np.array([0.02, -0.03, 0.01])
        contact.set_reference(p_ref)
        state.update(q, v)
        contact.compute(state)
        pdot, drift = fd.rate_fd(p, r, q, v), fd.drift_fd(p, r, q, v)
        rhs = -drift + kp * (p_ref - p(q)) - kd * pdot
        fd.check(contact.motion_rhs, rhs, fd.DRIFT_RTOL, f"{name} point rhs with gains")
        fd.assert_terms_matter(rhs, fd.DRIFT_RTOL, drift=drift, kp_e=kp * (p_ref - p(q)), kd_edot=kd * pdot)
