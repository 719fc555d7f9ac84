"""The tasks humanoid balance needs (issue 12): CoPTask, CapturePointRegionTask, RelativeFrameTask
and the external wrench in the dynamics, against independent references: the corner forces' own
moments, Pinocchio's CoM, finite differences of the frames' placements, Pinocchio's gravity
torques and frame Jacobians."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
import fd_helpers as fd

SOLE = "left_sole_link"
CORNERS = [np.array([x, y, 0.0]) for x, y in ((0.1, 0.065), (-0.1, 0.065), (-0.1, -0.065), (0.1, -0.065))]


def talos_standing(*tasks, feet=("left_sole_link", "right_sole_link")):
    r = fd.load("talos")
    ctrl = wbid.Controller(r.robot)
    for f in feet:
        ctrl.add_contact(wbid.SurfaceContact(r.robot, f, list(CORNERS), name=f, mu=0.8))
    com = wbid.CoMTask(name="com", weight=1.0, kp=100.0, kd=20.0)
    posture = wbid.PostureTask(r.robot, name="posture", weight=1e-3, kp=10.0, kd=6.3)
    for t in (com, posture, *tasks):
        ctrl.add_task(t)
    ctrl.update(r.q0, np.zeros(r.nv))
    com.set_reference(np.array(ctrl.state.com))
    posture.set_reference_from_configuration(r.q0)
    return r, ctrl


def local_cop(ctrl, r, wrench):
    """The CoP (sole frame x, y) of a net wrench [f; tau] in world axes at the sole frame."""
    _, R = fd.placement(r, r.frame(SOLE), r.q0)
    f, tau = R.T @ wrench[:3], R.T @ wrench[3:]
    return np.array([-tau[1], tau[0]]) / f[2]


def test_cop_rows_are_the_corner_forces_moments_about_the_reference():
    task = wbid.CoPTask(SOLE)
    r, ctrl = talos_standing(task)
    p = np.array([0.04, -0.02])
    task.set_reference(p)
    rows = task.compute_rows(ctrl)
    off = 0 if ctrl.contacts.names[0] == SOLE else 12
    _, R = fd.placement(r, r.frame(SOLE), r.q0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        f = rng.normal(size=24) * 100.0
        local = [R.T @ f[off + 3 * i: off + 3 * i + 3] for i in range(4)]
        moment = sum(np.cross(c - np.append(p, 0.0), fl) for c, fl in zip(CORNERS, local))
        np.testing.assert_allclose(np.asarray(rows.A_f) @ f, moment[:2], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(rows.lower, 0.0)
    np.testing.assert_array_equal(rows.upper, 0.0)
    assert task.name == "cop:" + SOLE and task.dim == 2


def test_cop_task_puts_the_soles_cop_where_asked():
    task = wbid.CoPTask(SOLE, weight=1e3)
    r, ctrl = talos_standing(task)
    free = ctrl.step(r.q0, np.zeros(r.nv))
    assert free.ok
    cop_free = local_cop(ctrl, r, np.array(ctrl.contact_force(SOLE)))
    p = np.array([0.05, 0.03])
    task.set_reference(p)
    sol = ctrl.step(r.q0, np.zeros(r.nv))
    assert sol.ok
    cop = local_cop(ctrl, r, np.array(ctrl.contact_force(SOLE)))
    assert np.linalg.norm(cop_free - p) > 0.03  # the task moved it
    np.testing.assert_allclose(cop, p, atol=1e-5)


def test_cop_task_refuses_a_point_contact_and_is_void_without_its_contact():
    r = fd.load("hyq")
    ctrl = wbid.Controller(r.robot)
    ctrl.add_contact(wbid.PointContact(r.robot, "lf_foot", name="lf_foot"))
    task = wbid.CoPTask("lf_foot")
    ctrl.add_task(task)
    ctrl.update(r.q0, np.zeros(r.nv))
    with pytest.raises(ValueError, match="point contact"):
        task.compute_rows(ctrl)
    void = wbid.CoPTask("rf_foot")
    rows = void.compute_rows(ctrl)
    assert np.all(np.asarray(rows.A_f) == 0.0)
    with pytest.raises(ValueError):
        task.set_reference(np.array([np.nan, 0.0]))


def test_capture_point_rows_against_pinocchio():
    r = fd.load("talos")
    A = np.array([[1.0, 0.0], [0.0, -1.0], [-1.0, 0.5]])
    b = np.array([0.1, 0.08, 0.05])
    omega, dt = 3.3, 0.05
    task = wbid.CapturePointRegionTask("xi", A, b, omega, dt)
    ctrl = r.controller(task)
    for q, v in fd.random_states(r, seed=4):
        rows = fd.rows_at(ctrl, task, q, v)
        c = pin.centerOfMass(r.model, r.data, q, v)
        cd = r.data.vcom[0].copy()
        J = pin.jacobianCenterOfMass(r.model, r.data, q)
        drift = fd.drift_fd(fd.com_function(r), r, q, v)
        fd.check(rows.A_qdd, dt / omega * A @ J[:2], fd.JAC_RTOL, "capture point J")
        upper = b - A @ (c + (1.0 / omega + dt) * cd + dt / omega * drift)[:2]
        fd.check(rows.upper, upper, fd.DRIFT_RTOL, "capture point bound")
        assert np.all(np.isneginf(rows.lower))
    assert task.is_inequality and task.omega == omega
    with pytest.raises(ValueError, match="omega"):
        wbid.CapturePointRegionTask("bad", A, b, 0.0)


def test_capture_point_region_holds_the_com_task_back():
    """A CoM reference 0.2 m to the side at level 1 pulls the capture point out of a region
    (x, y within 2 cm of the standing CoM) held at level 0: the solution's q̈ keeps
    A (ξ + dt ξ̇) <= b (Pinocchio's CoM Jacobian); without the region it leaves it."""
    omega, dt = 3.4, 0.05
    r, ctrl = talos_standing()
    com = ctrl.task("com")
    c0 = np.array(ctrl.state.com)
    A = np.vstack([np.eye(2), -np.eye(2)])
    b = np.concatenate([c0[:2] + 0.02, -(c0[:2] - 0.02)])
    v = np.zeros(r.nv)
    com.set_reference(c0 + np.array([0.0, 0.2, 0.0]))
    com.priority = 1
    ctrl.task("posture").priority = 1
    J = pin.jacobianCenterOfMass(r.model, r.data, r.q0)[:2]

    def lhs(sol):  # at rest: ξ = c, ξ̇ = c̈ / ω (J̇ q̇ = 0)
        return A @ (c0[:2] + dt / omega * J @ np.asarray(sol.qdd))

    loose = ctrl.step(r.q0, v)
    assert loose.ok and np.max(lhs(loose) - b) > 0.01
    ctrl.add_task(wbid.CapturePointRegionTask("xi", A, b, omega, dt))
    held = ctrl.step(r.q0, v)
    assert held.ok
    assert np.max(lhs(held) - b) < 1e-8
    assert np.max(lhs(held) - b) > -1e-3  # it binds: the CoM task pulls as far as it may


def test_relative_frame_rows_against_finite_differences():
    r = fd.load("talos")
    a, b = "arm_left_7_link", "arm_right_7_link"
    fa, fb = r.frame(a), r.frame(b)
    for kind, sel in ((wbid.FrameTaskType.Position, slice(0, 3)), (wbid.FrameTaskType.Pose, slice(0, 6))):
        task = wbid.RelativeFrameTask(r.robot, a, b, type=kind)
        ctrl = r.controller(task)
        for q, v in fd.random_states(r, seed=5):
            pa, Ra = fd.placement(r, fa, q)
            pb, Rb = fd.placement(r, fb, q)
            task.set_reference(pa - pb, Rb.T @ Ra)
            rows = fd.rows_at(ctrl, task, q, v)
            chart_a, chart_b = fd.frame_chart(r, fa, q), fd.frame_chart(r, fb, q)

            def f(x):
                return chart_a(x) - chart_b(x)

            fd.check(rows.A_qdd, fd.jacobian_fd(f, r, q)[sel], fd.JAC_RTOL, "relative J")
            fd.check(rows.b, -fd.drift_fd(f, r, q, v)[sel], fd.DRIFT_RTOL, "relative drift")


def test_relative_frame_gains_and_references_enter_b():
    r = fd.load("talos")
    a, b = "arm_left_7_link", "arm_right_7_link"
    fa, fb = r.frame(a), r.frame(b)
    kp, kd = np.arange(10.0, 70.0, 10.0), np.arange(1.0, 7.0)
    task = wbid.RelativeFrameTask(r.robot, a, b, type=wbid.FrameTaskType.Pose, kp=kp, kd=kd)
    ctrl = r.controller(task)
    rng = np.random.default_rng(6)
    for q, v in fd.random_states(r, seed=6):
        pa, Ra = fd.placement(r, fa, q)
        pb, Rb = fd.placement(r, fb, q)
        d_des = pa - pb + rng.uniform(-0.1, 0.1, 3)
        R_des = fd.random_rotation(rng, 0.3) @ Rb.T @ Ra
        v_des, a_des = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
        task.set_reference(d_des, R_des, v_des, a_des)
        rows = fd.rows_at(ctrl, task, q, v)
        chart_a, chart_b = fd.frame_chart(r, fa, q), fd.frame_chart(r, fb, q)

        def f(x):
            return chart_a(x) - chart_b(x)

        e = np.concatenate([d_des - (pa - pb), pin.log3(Rb @ R_des @ Ra.T)])
        rate, drift = fd.rate_fd(f, r, q, v), fd.drift_fd(f, r, q, v)
        target = a_des + kp * e + kd * (v_des - rate) - drift
        fd.check(rows.b, target, fd.DRIFT_RTOL, "relative b")
        fd.assert_terms_matter(target, fd.DRIFT_RTOL, a_des=a_des, kp_e=kp * e, kd_edot=kd * (v_des - rate),
                               drift=drift)
        np.testing.assert_allclose(task.error, e, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="two different frames"):
        wbid.RelativeFrameTask(r.robot, a, a)


def test_external_wrench_on_an_arm_is_carried_by_its_torques():
    """A fixed-base arm held still (a posture task, q̈ = 0 reachable exactly): tau = g(q) − Jᵀ w,
    Pinocchio's gravity torques and frame Jacobian (world axes at the frame)."""
    r = fd.load("panda")
    frame = fd.ROBOTS["panda"]
    ctrl = r.controller(wbid.PostureTask(r.robot, kp=10.0, kd=5.0))
    q = r.q0
    w = np.array([5.0, -3.0, 20.0, 0.5, -1.0, 0.3])
    ctrl.set_external_wrench(frame, w)
    np.testing.assert_array_equal(ctrl.external_wrench(frame), w)
    sol = ctrl.step(q, np.zeros(r.nv))
    assert sol.ok
    g = pin.computeGeneralizedGravity(r.model, r.data, q)
    pin.computeJointJacobians(r.model, r.data, q)
    pin.updateFramePlacements(r.model, r.data)
    J = pin.getFrameJacobian(r.model, r.data, r.frame(frame), pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(sol.qdd, 0.0, atol=1e-9)
    np.testing.assert_allclose(sol.tau, g - J.T @ w, atol=1e-8)
    ctrl.set_external_wrench(frame, 2 * w)  # replaced, not added
    np.testing.assert_allclose(ctrl.step(q, np.zeros(r.nv)).tau, g - 2 * J.T @ w, atol=1e-8)
    ctrl.clear_external_wrenches()
    np.testing.assert_allclose(ctrl.step(q, np.zeros(r.nv)).tau, g, atol=1e-8)
    with pytest.raises(ValueError):
        ctrl.set_external_wrench(frame, np.array([np.inf, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError):
        ctrl.set_external_wrench("nosuch", w)


def test_external_wrench_on_a_humanoid_changes_what_the_soles_carry():
    """Talos standing with a known 60 N upward and 40 N forward pull on its left hand: the soles'
    net force is m (g + c̈) − w, Newton's law on the whole robot (c̈ = J_c q̈ at rest, Pinocchio's
    CoM Jacobian); without the wrench the soles carry m (g + c̈)."""
    r, ctrl = talos_standing()
    w = np.array([40.0, 0.0, 60.0, 0.0, 0.0, 0.0])
    ctrl.set_external_wrench("arm_left_7_link", w)
    sol = ctrl.step(r.q0, np.zeros(r.nv))
    assert sol.ok
    mass = pin.computeTotalMass(r.model)
    J = pin.jacobianCenterOfMass(r.model, r.data, r.q0)

    def net_and_newton(sol):
        net = sum(np.array(ctrl.contact_force(f))[:3] for f in ("left_sole_link", "right_sole_link"))
        return net, mass * (np.array([0.0, 0.0, 9.81]) + J @ np.asarray(sol.qdd))

    net, newton = net_and_newton(sol)
    np.testing.assert_allclose(net, newton - w[:3], atol=1e-6)
    ctrl.clear_external_wrenches()
    net, newton = net_and_newton(ctrl.step(r.q0, np.zeros(r.nv)))
    np.testing.assert_allclose(net, newton, atol=1e-6)
    assert abs(net[2] - mass * 9.81) < 1.0 and abs(net[0]) < 1.0
