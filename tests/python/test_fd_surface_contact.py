"""SurfaceContact rows against finite differences of the frame's placement and of its corner
points' world positions p + R r_k (fd_helpers: steps and tolerances): 6 motion rows
[linear; angular] in world axes at the frame origin, J q̈ = −J̇ q̇ + Kp e − Kd [ṗ; ω] with
e = [p_ref − p; log(R_ref Rᵀ)]; the force Jacobian stacks the corners' point Jacobians; the
net force map gives the wrench at the frame origin, [Σ f_k; Σ (R r_k) × f_k]; the normal is the
frame's z axis."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
import fd_helpers as fd

FRAMES = {"panda": "panda_hand_tcp", "hyq": "lf_foot", "talos": "left_sole_link"}
L, W = 0.2, 0.1
RECTANGLE = [np.array([L / 2, W / 2, 0]), np.array([L / 2, -W / 2, 0]), np.array([-L / 2, -W / 2, 0]),
             np.array([-L / 2, W / 2, 0])]  # the order of SurfaceContact(length, width)
TRIANGLE = [np.array([0.1, 0.0, 0.0]), np.array([-0.05, 0.07, 0.0]), np.array([-0.04, -0.06, 0.0])]


def _contact(r, frame, shape):
    if shape == "rectangle":
        return wbid.SurfaceContact(r.robot, frame, L, W), RECTANGLE
    return wbid.SurfaceContact(r.robot, frame, TRIANGLE), TRIANGLE


@pytest.mark.parametrize("shape", ["rectangle", "triangle"])
@pytest.mark.parametrize("name", fd.ROBOTS)
def test_rows_against_finite_differences(name, shape):
    r = fd.load(name)
    fid = r.frame(FRAMES[name])
    contact, corners = _contact(r, FRAMES[name], shape)
    state = wbid.RobotState(r.robot)
    rng = np.random.default_rng(61)
    for q, v in fd.random_states(r, seed=61):
        state.update(q, v)
        contact.compute(state)
        f = fd.frame_chart(r, fid, q)
        fd.check(contact.motion_jacobian, fd.jacobian_fd(f, r, q), fd.JAC_RTOL, f"{name} surface J")
        fd.check(contact.motion_rhs, -fd.drift_fd(f, r, q, v), fd.DRIFT_RTOL, f"{name} surface drift")
        Jf = np.vstack([fd.jacobian_fd(fd.point_function(r, fid, c), r, q) for c in corners])
        fd.check(contact.force_jacobian, Jf, fd.JAC_RTOL, f"{name} corner Jacobians")
        _, R = fd.placement(r, fid, q)
        forces = rng.normal(size=(len(corners), 3))
        wrench = np.concatenate([forces.sum(0), sum(np.cross(R @ c, fk) for c, fk in zip(corners, forces))])
        fd.check(contact.net_force_map @ forces.ravel(), wrench, 1e-12, f"{name} net wrench")
        np.testing.assert_allclose(contact.normal, R[:, 2], atol=1e-12)
        assert not np.asarray(contact.motion_force_matrix).any()
    assert contact.motion_dim == 6 and contact.force_dim == 3 * len(corners)


@pytest.mark.parametrize("name", ["panda", "talos"])
def test_drift_gains(name):
    r = fd.load(name)
    fid = r.frame(FRAMES[name])
    contact, _ = _contact(r, FRAMES[name], "rectangle")
    kp, kd = 40.0, 6.0
    contact.set_drift_gains(kp, kd)
    state = wbid.RobotState(r.robot)
    rng = np.random.default_rng(62)
    for q, v in fd.random_states(r, seed=62):
        p, R = fd.placement(r, fid, q)
        p_ref, R_ref = p + rng.uniform(-0.03, 0.03, 3), fd.random_rotation(rng, 0.1) @ R
        contact.set_reference(p_ref, R_ref)
        state.update(q, v)
        contact.compute(state)
        f = fd.frame_chart(r, fid, q)
        e = np.concatenate([p_ref - p, pin.log3(R_ref @ R.T)])
        xdot, drift = fd.rate_fd(f, r, q, v), fd.drift_fd(f, r, q, v)
        rhs = -drift + kp * e - kd * xdot
        fd.check(contact.motion_rhs, rhs, fd.DRIFT_RTOL, f"{name} surface rhs with gains")
        fd.assert_terms_matter(rhs, fd.DRIFT_RTOL, drift=drift, kp_e=kp * e, kd_edot=kd * xdot)
