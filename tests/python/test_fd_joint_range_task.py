"""JointRangeTask, an inequality task: lower <= A q̈ <= upper must mean q_min <= x(q̈) <= q_max
for the selected joints' positions at the horizon dt, x(q̈) = (q ⊕ (dt v + dt² q̈ / 2))_j
(Pinocchio's integrate, the independent reference). x is affine in q̈, so finite differences
in q̈ give its slope exactly (to round-off): the rows must be A = (2 / dt²) ∂x/∂q̈ and the
bounds (2 / dt²)(q_lim − x(0)); a q̈ on a bound puts the joint on its limit at the horizon."""

import numpy as np
import pytest

import wbid
import fd_helpers as fd

JOINTS = {
    "panda": ["panda_joint4", "panda_finger_joint2", "panda_joint1"],
    "hyq": ["lf_kfe_joint", "rh_haa_joint"],
    "talos": ["leg_left_4_joint", "arm_right_2_joint", "torso_1_joint"],
}
DT = 0.05


def _horizon(r, q, v, iq):
    return lambda qdd: fd.integrate(r, q, DT * v + 0.5 * DT**2 * qdd)[iq]


@pytest.mark.parametrize("name", fd.ROBOTS)
def test_bounds_are_the_limits_at_the_horizon(name):
    r = fd.load(name)
    joints = JOINTS[name]
    ids = [r.model.getJointId(j) for j in joints]
    iq = np.array([r.model.joints[i].idx_q for i in ids])
    q_min, q_max = r.model.lowerPositionLimit[iq].copy(), r.model.upperPositionLimit[iq].copy()
    q_min[-1] = -np.inf  # an absent bound stays absent
    task = wbid.JointRangeTask(r.robot, "range", joints, q_min, q_max, dt=DT)
    assert task.is_inequality
    ctrl = r.controller(task)
    k = 2 / DT**2
    for q, v in fd.random_states(r, seed=41):
        rows = fd.rows_at(ctrl, task, q, v)
        x = _horizon(r, q, v, iq)
        A = fd.dense_qdd(rows, r.nv)
        slope = np.array([(x(e) - x(-e)) / 2 for e in np.eye(r.nv)]).T  # exact: x is affine
        fd.check(A, k * slope, 1e-9, f"{name} joint range A")
        finite = np.isfinite(q_min)
        fd.check(rows.lower[finite], k * (q_min - x(np.zeros(r.nv)))[finite], 1e-9, f"{name} lower")
        fd.check(rows.upper, k * (q_max - x(np.zeros(r.nv))), 1e-9, f"{name} upper")
        assert rows.lower[-1] == -np.inf and np.all(rows.lower[finite] < rows.upper[finite])
        # q̈ on each bound: the joints reach their limits at the horizon.
        on_lower, on_upper = A.T @ np.where(finite, rows.lower, 0), A.T @ rows.upper
        np.testing.assert_allclose(x(on_lower)[finite], q_min[finite], atol=1e-12)
        np.testing.assert_allclose(x(on_upper), q_max, atol=1e-12)
        # The velocity term dt v moves every bound by k dt v_j, far beyond the tolerance.
        assert np.abs(k * DT * (A @ v)).min() > 1e-3 * np.abs(rows.upper).max()
