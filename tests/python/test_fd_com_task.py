"""CoMTask (J_com q̈ = c̈_des + Kp (c_des − c) + Kd (ċ_des − ċ) − J̇_com q̇) and CoMForceTask
(Σ f = m (c̈_ref − g)) against finite differences of Pinocchio's centre of mass c(q)
(fd_helpers: steps and tolerances)."""

import numpy as np
import pytest

import wbid
import fd_helpers as fd
from wbid.problems import HYQ_FEET


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_jacobian(name):
    """(On a fixed-base arm J_com was scaled by m_moving / m_total: robot.mass counted the root link
    fixed to the world.)"""
    r = fd.load(name)
    task = wbid.CoMTask()
    ctrl = r.controller(task)
    c = fd.com_function(r)
    for q, v in fd.random_states(r, seed=11):
        task.set_reference(c(q))
        rows = fd.rows_at(ctrl, task, q, v)
        fd.check(rows.A_qdd, fd.jacobian_fd(c, r, q), fd.JAC_RTOL, f"{name} J_com")


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_drift(name):
    r = fd.load(name)
    task = wbid.CoMTask()  # kp = kd = 0: b = −J̇ q̇
    ctrl = r.controller(task)
    c = fd.com_function(r)
    for q, v in fd.random_states(r, seed=11):
        task.set_reference(c(q))
        rows = fd.rows_at(ctrl, task, q, v)
        fd.check(rows.b, -fd.drift_fd(c, r, q, v), fd.DRIFT_RTOL, f"{name} CoM drift", floor=1e-2)
        np.testing.assert_array_equal(rows.upper, rows.lower)


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_gains_and_references_enter_b(name):
    r = fd.load(name)
    kp, kd = np.array([10.0, 20.0, 30.0]), np.array([1.0, 2.0, 3.0])
    task = wbid.CoMTask(kp=kp, kd=kd)
    ctrl = r.controller(task)
    c = fd.com_function(r)
    rng = np.random.default_rng(12)
    for q, v in fd.random_states(r, seed=12):
        c_des, v_des, a_des = c(q) + rng.uniform(-0.1, 0.1, 3), rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        task.set_reference(c_des, v_des, a_des)
        rows = fd.rows_at(ctrl, task, q, v)
        e, cdot, drift = c_des - c(q), fd.rate_fd(c, r, q, v), fd.drift_fd(c, r, q, v)
        b = a_des + kp * e + kd * (v_des - cdot) - drift
        fd.check(rows.b, b, fd.DRIFT_RTOL, f"{name} CoM b")
        fd.assert_terms_matter(b, fd.DRIFT_RTOL, a_des=a_des, kp_e=kp * e, kd_edot=kd * (v_des - cdot),
                               drift=drift)
        np.testing.assert_allclose(task.error, e, atol=1e-12)


def test_mask():
    r = fd.load("talos")
    full, masked = wbid.CoMTask("full", kp=40.0, kd=5.0), wbid.CoMTask("masked", kp=40.0, kd=5.0)
    masked.mask = np.array([1.0, 1.0, 0.0])
    ctrl = r.controller(full, masked)
    q, v = fd.random_states(r, seed=13, n=1)[0]
    for task in (full, masked):
        task.set_reference(fd.com_function(r)(q) + 0.05)
    ctrl.update(q, v)
    a, b = full.compute_rows(ctrl), masked.compute_rows(ctrl)
    np.testing.assert_array_equal(b.A_qdd[:2], a.A_qdd[:2])
    np.testing.assert_array_equal(b.b[:2], a.b[:2])
    assert not b.A_qdd[2].any() and b.b[2] == 0 and abs(a.b[2]) > 0.1


def test_com_force_task_is_newtons_law():
    """HyQ on its four feet: A_f sums the forces (identity per foot), b = m (c̈_ref − g); the CoM
    velocity in the Kd term from the FD of c."""
    r = fd.load("hyq")
    kp, kd = np.array([10.0, 20.0, 30.0]), np.array([1.0, 2.0, 3.0])
    task = wbid.CoMForceTask(kp=kp, kd=kd)
    ctrl = r.controller(task)
    for foot in HYQ_FEET:
        ctrl.add_contact(wbid.PointContact(r.robot, foot))
    c = fd.com_function(r)
    q, v = fd.random_states(r, seed=14, n=1)[0]
    c_des, v_des, a_des = c(q) + 0.05, np.array([0.1, -0.2, 0.3]), np.array([0.5, 0.4, -0.3])
    task.set_reference(c_des, v_des, a_des)
    ctrl.update(q, v)
    for foot in HYQ_FEET:  # update() does not compute the contacts (step does)
        ctrl.contact(foot).compute(ctrl.state)
    rows = task.compute_rows(ctrl)
    assert np.asarray(rows.A_qdd).shape[1] == 0
    np.testing.assert_array_equal(rows.A_f, np.tile(np.eye(3), 4))
    m, g = r.robot.mass, np.asarray(r.robot.gravity)
    b = m * (a_des + kp * (c_des - c(q)) + kd * (v_des - fd.rate_fd(c, r, q, v)) - g)
    fd.check(rows.b, b, 1e-8, "CoM force b")
    assert g[2] < -9 and m > 50


@pytest.mark.parametrize("name", ["panda", "ur5", "hyq"])
def test_mass_is_that_of_the_moving_bodies(name):
    """robot.mass (m in CoMForceTask, the force scale) = Pinocchio's total mass, which leaves out
    a fixed base's root link as the CoM does."""
    import pinocchio as pin
    from wbid_helpers import pin_model

    assert wbid.load_robot(name).mass == pytest.approx(pin.computeTotalMass(pin_model(name)), rel=1e-12)
