"""PostureTask (q̈_j = q̈_des + Kp (q_des − q_j) + Kd (q̇_des − q̇_j) on the selected joints, in the
order given) against finite differences of its error function q ↦ q_j: the rows must select
the velocity index of each joint's configuration coordinate (Pinocchio's idx_q / idx_v, a shift
of one past a free flyer's quaternion), and 1-DoF joint coordinates have no drift
(fd_helpers: steps and tolerances)."""

import numpy as np
import pytest

import wbid
import fd_helpers as fd

JOINTS = {  # a shuffled selection, prismatic fingers on Panda
    "panda": ["panda_joint7", "panda_finger_joint1", "panda_joint2"],
    "hyq": ["rh_kfe_joint", "lf_haa_joint", "lh_hfe_joint"],
    "talos": ["arm_left_4_joint", "leg_right_3_joint", "torso_2_joint", "head_1_joint"],
}


def _coordinates(r, joints):
    if not joints:  # all actuated joints, in the robot's order
        joints = r.robot.actuated_joint_names
        assert joints == list(r.model.names)[2 if r.floating else 1:]
    return np.array([r.model.joints[r.model.getJointId(j)].idx_q for j in joints])


@pytest.mark.parametrize("selection", ["all", "some"])
@pytest.mark.parametrize("name", fd.ROBOTS)
def test_rows_are_the_derivatives_of_the_joint_coordinates(name, selection):
    r = fd.load(name)
    joints = JOINTS[name] if selection == "some" else []
    task = wbid.PostureTask(r.robot, joints=joints)  # kp = kd = 0: b = 0 (no drift)
    ctrl = r.controller(task)
    iq = _coordinates(r, joints)
    f = lambda q: q[iq]  # noqa: E731
    for q, v in fd.random_states(r, seed=31):
        task.set_reference(q[iq])
        rows = fd.rows_at(ctrl, task, q, v)
        assert rows.rows == len(iq) == task.dim
        fd.check(fd.dense_qdd(rows, r.nv), fd.jacobian_fd(f, r, q), fd.JAC_RTOL, f"{name} posture J")
        np.testing.assert_allclose(fd.drift_fd(f, r, q, v), 0, atol=1e-6)
        np.testing.assert_array_equal(rows.b, 0)


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_gains_and_references_enter_b(name):
    r = fd.load(name)
    joints = JOINTS[name]
    n = len(joints)
    kp, kd = 10.0 * np.arange(1, n + 1), np.arange(1.0, n + 1)
    task = wbid.PostureTask(r.robot, joints=joints, kp=kp, kd=kd)
    ctrl = r.controller(task)
    iq = _coordinates(r, joints)
    f = lambda q: q[iq]  # noqa: E731
    rng = np.random.default_rng(32)
    for q, v in fd.random_states(r, seed=32):
        q_des, v_des, a_des = q[iq] + rng.uniform(-0.2, 0.2, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        task.set_reference(q_des, v_des, a_des)
        rows = fd.rows_at(ctrl, task, q, v)
        qdot = fd.rate_fd(f, r, q, v)
        b = a_des + kp * (q_des - q[iq]) + kd * (v_des - qdot)
        fd.check(rows.b, b, 1e-8, f"{name} posture b")
        fd.assert_terms_matter(b, 1e-8, a_des=a_des, kp_e=kp * (q_des - q[iq]), kd_edot=kd * (v_des - qdot))
        np.testing.assert_array_equal(rows.upper, rows.lower)


def test_mask():
    r = fd.load("talos")
    joints = JOINTS["talos"]
    mask = np.array([1.0, 0.0, 1.0, 0.0])
    full = wbid.PostureTask(r.robot, "full", joints=joints, kp=10.0, kd=2.0)
    masked = wbid.PostureTask(r.robot, "masked", joints=joints, kp=10.0, kd=2.0)
    masked.mask = mask
    ctrl = r.controller(full, masked)
    q = fd.random_states(r, seed=33, n=1)[0][0]
    v = np.zeros(r.nv)  # every row of b is kp 0.1 = 1
    iq = _coordinates(r, joints)
    for task in (full, masked):
        task.set_reference(q[iq] + 0.1)
    ctrl.update(q, v)
    a, b = full.compute_rows(ctrl), masked.compute_rows(ctrl)
    Aa, Ab, keep = fd.dense_qdd(a, r.nv), fd.dense_qdd(b, r.nv), mask == 1
    np.testing.assert_array_equal(Ab[keep], Aa[keep])
    np.testing.assert_array_equal(b.b[keep], a.b[keep])
    assert not Ab[~keep].any() and not b.b[~keep].any()
    assert np.abs(Aa[~keep]).max() == 1 and np.all(np.abs(a.b[~keep]) > 0.5)
