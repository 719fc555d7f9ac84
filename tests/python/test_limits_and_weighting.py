"""Each feasibility limit binds where it should, and the force weightings differ as designed."""

import numpy as np
import pytest

import wbid
from wbid_helpers import HYQ_FEET, hyq_standing, settings


def _ur5(limits: wbid.JointLimitSettings, formulation="reduced"):
    robot = wbid.load_robot("ur5")
    ctrl = wbid.Controller(robot, settings(formulation, acc_reg=0.0, force_reg=0.0, torque_limits=False))
    ctrl.joint_limits.settings = limits
    posture = wbid.PostureTask(robot, kp=100.0, kd=20.0)
    ctrl.add_task(posture)
    return robot, ctrl, posture


def _active(ctrl, block):
    return {(a.row, a.upper, a.source) for a in ctrl.active_constraints() if a.block == block}


@pytest.mark.parametrize("formulation", ["full", "reduced"])
def test_acceleration_limit_binds(formulation):
    robot, ctrl, posture = _ur5(wbid.JointLimitSettings(acceleration=True), formulation)
    ctrl.joint_limits.set_acceleration_limit(np.full(6, 2.0))
    q = np.zeros(6)
    posture.set_reference(np.array([1.0, -1.0, 0.001, 0, 0, 0]))  # qdd_ref = 100, -100, 0.1
    sol = ctrl.step(q, np.zeros(6))
    assert sol.ok, sol.message
    np.testing.assert_allclose(sol.qdd[:3], [2.0, -2.0, 0.1], atol=1e-9)
    assert _active(ctrl, "joint_limits") == {(0, True, "acceleration"), (1, False, "acceleration")}


def test_velocity_limit_binds():
    dt = 0.01
    robot, ctrl, posture = _ur5(wbid.JointLimitSettings(velocity=True, dt=dt))
    v = np.zeros(6)
    v[0] = robot.velocity_limit[0] - 0.001  # 1 mrad/s below the limit
    posture.set_reference(np.array([1.0, 0, 0, 0, 0, 0]))
    sol = ctrl.step(np.zeros(6), v)
    assert sol.ok
    assert v[0] + dt * sol.qdd[0] == pytest.approx(robot.velocity_limit[0], abs=1e-9)
    assert (0, True, "velocity") in _active(ctrl, "joint_limits")


def test_position_limit_binds():
    dt = 0.05
    robot, ctrl, posture = _ur5(wbid.JointLimitSettings(position=True, velocity=True, dt=dt))
    ctrl.joint_limits.set_position_limits(np.full(6, -1.0), np.full(6, 1.0))
    q = np.zeros(6)
    q[1] = 0.99
    posture.set_reference(np.array([0, 3.0, 0, 0, 0, 0]))
    sol = ctrl.step(q, np.zeros(6))
    assert sol.ok
    assert q[1] + 0.5 * dt**2 * sol.qdd[1] == pytest.approx(1.0, abs=1e-9)
    assert (1, True, "position") in _active(ctrl, "joint_limits")


@pytest.mark.parametrize("formulation", ["full", "reduced"])
def test_torque_limit_binds(formulation):
    robot, ctrl, q, com = hyq_standing(formulation)
    free = ctrl.step(q, np.zeros(robot.nv)).tau
    limit = 0.8 * np.abs(free).max()  # below what standing wants from the most loaded joint
    ctrl.torque_limits.set_limits(np.full(12, -limit), np.full(12, limit))
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.ok, sol.message
    assert np.abs(sol.tau).max() == pytest.approx(limit, abs=1e-9)
    active = _active(ctrl, "torque_limits")
    assert active
    for row, upper, _ in active:
        assert sol.tau[row] == pytest.approx(limit if upper else -limit, abs=1e-9)


@pytest.mark.parametrize("formulation", ["full", "reduced"])
def test_screening_the_limits_gives_the_unscreened_solution(formulation):
    # Screening solves without the limits first and keeps that answer only if it satisfies them:
    # the answer must be the one of the whole QP, whether a limit binds or not.
    robot, ctrl, q, com = hyq_standing(formulation)
    _, plain, _, _ = hyq_standing(formulation, screen_constraints=False)
    v = np.zeros(robot.nv)
    free = ctrl.step(q, v).tau
    for scale in (2.0, 0.8):  # torque limits slack, then binding on the most loaded joints
        limit = scale * np.abs(free).max()
        for c in (ctrl, plain):
            c.torque_limits.set_limits(np.full(12, -limit), np.full(12, limit))
        a, b = ctrl.step(q, v), plain.step(q, v)
        assert a.ok and b.ok, (a.message, b.message)
        np.testing.assert_allclose(a.tau, b.tau, atol=1e-8)
        np.testing.assert_allclose(a.qdd, b.qdd, atol=1e-8)
        assert bool(_active(ctrl, "torque_limits")) == (scale < 1)
        assert ctrl.qp.l.size == plain.qp.l.size - (12 if scale > 1 else 0)


def test_force_weightings_differ_and_minimise_their_measure():
    """Statically indeterminate stance (4 feet): identity gives the smallest ||f||, minimise torques
    the smallest ||tau||, and a user W yet other forces."""
    out = {}
    for weighting in ("identity", "matrix", "torques"):
        robot, ctrl, q, com = hyq_standing(force_reg=1e-6)
        reg = ctrl.force_regularization
        if weighting == "matrix":
            reg.set_matrix(np.array([[1.0, 0.0, 0.6], [0.0, 1.0, 0.0], [0.6, 0.0, 1.0]]))
        elif weighting == "torques":
            reg.weighting = wbid.ForceWeighting.MinimizeTorques
        sol = ctrl.step(q, np.zeros(robot.nv))
        assert sol.ok, sol.message
        assert np.abs(sol.qdd).max() < 0.1  # the tasks hold the robot still in all three cases
        out[weighting] = sol.f, sol.tau
    f = {k: np.linalg.norm(v[0]) for k, v in out.items()}
    tau = {k: np.linalg.norm(v[1]) for k, v in out.items()}
    assert f["identity"] < f["matrix"] and f["identity"] < f["torques"]
    assert tau["torques"] < tau["identity"] and tau["torques"] < tau["matrix"]
    for a, b in (("identity", "matrix"), ("identity", "torques"), ("matrix", "torques")):
        assert np.linalg.norm(out[a][0] - out[b][0]) > 1.0, (a, b)


def test_contacts_can_be_added_and_removed():
    robot, ctrl, q, com = hyq_standing()
    assert ctrl.contact_names == HYQ_FEET
    ctrl.remove_contact("rh_foot")
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.ok and sol.f.size == 9
    assert set(ctrl.contact_forces()) == set(HYQ_FEET[:3])
    ctrl.remove_contact("lf_foot")
    # Unloading with a max normal force ramp: the released foot carries what it is allowed to.
    ctrl.add_contact(wbid.PointContact(robot, "rh_foot"))
    ctrl.add_contact(wbid.PointContact(robot, "lf_foot"))
    assert ctrl.contact_names == HYQ_FEET  # new objects with the names take the names' places
    ctrl.contact("rh_foot").set_normal_force_bounds(0.0, 20.0)
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.ok
    assert ctrl.contact_force("rh_foot")[2] <= 20.0 + 1e-9
    with pytest.raises(ValueError):
        ctrl.add_contact(wbid.PointContact(robot, "rh_foot"))
    with pytest.raises(ValueError):
        ctrl.remove_contact("nope")


def test_leg_elimination_follows_contact_switches():
    """Contacts released and re-added: they take back their places (the same contact set, not a
    permutation of it), and the QP is still the eliminated one (12 free variables for HyQ), with
    the solution of the QP that keeps the equalities."""
    out = {}
    for eliminate in (True, False):
        robot, ctrl, q, com = hyq_standing(eliminate_contacts=eliminate)
        for foot in ("lf_foot", "rh_foot"):  # lift-off and touchdown of two legs
            contact = ctrl.contact(foot)
            ctrl.remove_contact(foot)
            assert ctrl.step(q, np.zeros(robot.nv)).ok
            ctrl.add_contact(contact)
        sol = ctrl.step(q, np.zeros(robot.nv))
        assert sol.ok, sol.message
        assert ctrl.contact_names == HYQ_FEET
        out[eliminate] = sol.tau, ctrl.qp.g.size, ctrl.qp.b.size
    assert out[True][1:] == (12, 0)
    assert out[False][1:] == (30, 18)
    np.testing.assert_allclose(out[True][0], out[False][0], atol=1e-8 * np.abs(out[False][0]).max())
