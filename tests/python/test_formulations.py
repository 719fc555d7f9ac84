"""Full vs reduced formulations, both QP backends, and constraint satisfaction."""

import numpy as np
import pytest

import wbid
from wbid import problems
from wbid_helpers import HYQ_FEET, hyq_standing, random_hyq_state, settings


def _random_problem(rng, formulation):
    """HyQ with a random set of tasks, contacts and limits (the same for a given rng state).
    "reduced-dense" is the reduced formulation without the leg-by-leg elimination."""
    n_feet = int(rng.integers(2, 5))
    dense = formulation == "reduced-dense"
    robot, ctrl, q0, com = hyq_standing("reduced" if dense else formulation, n_feet=n_feet,
                                        eliminate_contacts=not dense)
    com.set_reference(np.array([0.0, 0.0, 0.58]) + 0.05 * rng.uniform(-1, 1, 3))
    if rng.uniform() < 0.5:
        ctrl.add_task(wbid.TorqueTask(robot.na, weight=10 ** rng.uniform(-6, -3)))
    if rng.uniform() < 0.5:
        swing = wbid.FrameTask(robot, HYQ_FEET[-1], name="swing", type=wbid.FrameTaskType.Position,
                               kp=200.0, kd=30.0)
        swing.set_reference(np.array([0.37, -0.3, 0.05]) + 0.05 * rng.uniform(-1, 1, 3))
        ctrl.add_task(swing)
    if rng.uniform() < 0.3:
        force = wbid.CoMForceTask(weight=1e-3, kp=50.0, kd=10.0)
        force.set_reference(np.array([0.0, 0.0, 0.6]))
        ctrl.add_task(force)
    if rng.uniform() < 0.5:
        tau_max = rng.uniform(60, 150) * np.ones(robot.na)
        ctrl.torque_limits.set_limits(-tau_max, tau_max)
    if rng.uniform() < 0.5:
        ctrl.joint_limits.settings = wbid.JointLimitSettings(velocity=True, position=True, dt=0.05)
    return robot, ctrl, q0


def _check_constraints(robot, ctrl, sol, tol=1e-9):
    """Every constraint of the problem holds at the solution, checked from its definition."""
    lim = ctrl.torque_limits
    assert np.all(sol.tau <= lim.tau_max + tol) and np.all(sol.tau >= lim.tau_min - tol)
    mu = 0.7 * np.cos(np.pi / 4)  # inner 4-facet pyramid, normal +z, tangents x and y
    for name, f in ctrl.contact_forces().items():
        assert f[2] >= -tol
        assert abs(f[0]) <= mu * f[2] + tol and abs(f[1]) <= mu * f[2] + tol
    st = ctrl.joint_limits.settings
    if st.velocity or st.position:
        v, q, dt = ctrl.state.v[6:], ctrl.state.q[7:], st.dt
        qdd = sol.qdd[6:]
        if st.velocity:
            assert np.all(np.abs(v + dt * qdd) <= robot.velocity_limit + tol * (1 + dt))
        if st.position:
            qn = q + dt * v + 0.5 * dt**2 * qdd
            assert np.all(qn <= robot.upper_position_limit + tol) and np.all(qn >= robot.lower_position_limit - tol)


def test_full_and_reduced_agree_on_random_problems():
    checked = 0
    for seed in range(110):
        sols = {}
        for formulation in ("full", "reduced", "reduced-dense"):
            rng = np.random.default_rng(seed)
            robot, ctrl, q0 = _random_problem(rng, formulation)
            q, v = random_hyq_state(robot, rng, q0)
            sol = ctrl.step(q, v)
            sols[formulation] = (sol.status, sol.qdd, sol.tau, sol.f)
            if sol.ok:
                _check_constraints(robot, ctrl, sol)
        (sa, *a) = sols["reduced-dense"]
        for other in ("full", "reduced"):
            (sb, *b) = sols[other]
            assert sa == sb, f"seed {seed}, {other}"
            if sa != wbid.SolveStatus.Solved:
                continue
            for x, y in zip(a, b):
                assert np.linalg.norm(x - y) <= 1e-8 * (1 + np.linalg.norm(y)), f"seed {seed}, {other}"
        checked += sa == wbid.SolveStatus.Solved
    assert checked >= 100


def test_backends_agree_on_talos_standing():
    """Talos on two 6D soles (4 corner forces each): every backend gives the same answer."""
    results = {}
    for formulation in ("full", "reduced"):
        for solver in wbid.available_solvers():
            robot, ctrl, q, com = problems.talos_standing(formulation, solver, force_regularization=1.0)
            com.set_reference(ctrl.state.com + np.array([0.01, 0.02, -0.01]))
            sol = ctrl.step(q, np.zeros(robot.nv))
            assert sol.ok, sol.message
            results[formulation, solver] = sol.tau, np.concatenate(list(ctrl.contact_forces().values()))
            # Wrench z-moment sign aside, the total vertical force carries most of the weight.
            assert 0.9 * robot.mass * 9.81 < sum(w[2] for w in ctrl.contact_forces().values())
    ref_tau, ref_f = results["reduced", "eiquadprog"]
    for key, (tau, f) in results.items():
        assert np.linalg.norm(tau - ref_tau) <= 1e-8 * (1 + np.linalg.norm(ref_tau)), key
        assert np.linalg.norm(f - ref_f) <= 1e-8 * (1 + np.linalg.norm(ref_f)), key


def test_surface_contact_keeps_the_centre_of_pressure_in_the_sole():
    robot, ctrl, q, com = problems.talos_standing(n_soles=1)
    length, width = 0.2, 0.1
    # Ask for a large CoM acceleration sideways: the sole's corner forces limit the moment.
    com.set_reference(ctrl.state.com + np.array([0.05, 0.2, 0.0]))
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.ok, sol.message
    fid = robot.frame_id("left_sole_link")
    R = ctrl.state.frame_rotation(fid)
    wrench = ctrl.contact_force("left_sole_link")
    f_local, m_local = R.T @ wrench[:3], R.T @ wrench[3:]
    cop = np.array([-m_local[1], m_local[0]]) / f_local[2]
    assert f_local[2] > 0
    assert abs(cop[0]) <= length / 2 + 1e-9 and abs(cop[1]) <= width / 2 + 1e-9


def test_bad_input_raises_clear_errors():
    robot, ctrl, q, _ = hyq_standing()
    v = np.zeros(robot.nv)
    with pytest.raises(ValueError, match="size"):
        ctrl.step(q[:-1], v)
    with pytest.raises(ValueError, match="size"):
        ctrl.step(q, v[:-1])
    bad = q.copy()
    bad[9] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        ctrl.step(bad, v)
    with pytest.raises(ValueError, match="unknown frame 'lf_fot'"):
        wbid.PointContact(robot, "lf_fot")
    with pytest.raises(ValueError, match="unknown QP solver"):
        ctrl.solver = "cplex"
    with pytest.raises(ValueError):
        wbid.load_robot("no_such_robot")
    with pytest.raises(ValueError, match="file not found"):
        wbid.RobotModel.from_urdf("/nope.urdf")
    with pytest.raises(ValueError, match="size"):
        wbid.PostureTask(robot).set_reference(np.zeros(3))
    assert ctrl.step(q, v).ok  # still usable after the errors
