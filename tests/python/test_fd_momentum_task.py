"""MomentumTask (A_g q̈ = ḣ_des + Kd (h_des − h) − Ȧ_g q̇, rows [linear; angular] about the CoM,
world axes; Kp unused) against finite differences of Pinocchio's centroidal momentum h(q, v):
A_g = ∂h/∂v (h is linear in v: the differences are exact to round-off) and Ȧ_g q̇ =
d/dt h(q ⊕ t v, v), the momentum rate at q̈ = 0 (fd_helpers: steps and tolerances)."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
import fd_helpers as fd


def _map_fd(r, q, v, eps=1e-6):
    return np.array([(fd.momentum(r, q, v + eps * e) - fd.momentum(r, q, v - eps * e)) / (2 * eps)
                     for e in np.eye(r.nv)]).T


def _rate_fd(r, q, v):
    return fd.rate_fd(lambda qq: fd.momentum(r, qq, v), r, q, v)


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_map_and_drift(name):
    r = fd.load(name)
    task = wbid.MomentumTask()  # kd = 0, references 0: b = −Ȧ_g q̇
    ctrl = r.controller(task)
    c = fd.com_function(r)
    for q, v in fd.random_states(r, seed=21):
        rows = fd.rows_at(ctrl, task, q, v)
        fd.check(rows.A_qdd, _map_fd(r, q, v), fd.JAC_RTOL, f"{name} A_g")
        drift = _rate_fd(r, q, v)
        fd.check(rows.b, -drift, fd.DRIFT_RTOL, f"{name} momentum drift")
        fd.check(rows.b[3:], -drift[3:], fd.DRIFT_RTOL, f"{name} angular momentum drift")
        # The linear rows are m times the CoM's: m J_com and m J̇_com q̇ (FD of c(q)), m the
        # mass of the moving bodies (Pinocchio's total mass; a fixed root link is not moved).
        m = pin.computeTotalMass(r.model)
        fd.check(rows.A_qdd[:3], m * fd.jacobian_fd(c, r, q), fd.JAC_RTOL, f"{name} m J_com")
        fd.check(rows.b[:3], -m * fd.drift_fd(c, r, q, v), fd.DRIFT_RTOL, f"{name} m J̇_com q̇")


@pytest.mark.parametrize("name", ["hyq", "talos"])
def test_gains_and_references_enter_b(name):
    r = fd.load(name)
    kd = np.arange(1.0, 7.0)
    task = wbid.MomentumTask(kd=kd)
    task.kp = 100.0  # unused: momentum has no position
    ctrl = r.controller(task)
    rng = np.random.default_rng(22)
    for q, v in fd.random_states(r, seed=22):
        h_des, rate_des = rng.uniform(-5, 5, 6), rng.uniform(-5, 5, 6)
        task.set_reference(h_des, rate_des)
        rows = fd.rows_at(ctrl, task, q, v)
        h, drift = fd.momentum(r, q, v), _rate_fd(r, q, v)
        b = rate_des + kd * (h_des - h) - drift
        fd.check(rows.b, b, fd.DRIFT_RTOL, f"{name} momentum b")
        fd.assert_terms_matter(b, fd.DRIFT_RTOL, rate_des=rate_des, kd_e=kd * (h_des - h), drift=drift)
        np.testing.assert_allclose(task.error, h_des - h, atol=1e-10 * np.abs(h).max())


def test_angular_mask():
    """The humanoid's use: mask [0 0 0 1 1 1] keeps the angular rows only."""
    r = fd.load("talos")
    full = wbid.MomentumTask("full", kd=5.0)
    masked = wbid.MomentumTask("masked", kd=5.0, mask=[0, 0, 0, 1, 1, 1])
    ctrl = r.controller(full, masked)
    q, v = fd.random_states(r, seed=23, n=1)[0]
    ctrl.update(q, v)
    a, b = full.compute_rows(ctrl), masked.compute_rows(ctrl)
    np.testing.assert_array_equal(b.A_qdd[3:], a.A_qdd[3:])
    np.testing.assert_array_equal(b.b[3:], a.b[3:])
    assert not b.A_qdd[:3].any() and not b.b[:3].any()
    assert np.abs(a.A_qdd[:3]).max() > 1 and np.abs(a.b[:3]).max() > 1
