"""Strict priorities (HierarchySolver, Controller levels) against independent references: a
cascade of generic QPs (hierarchy_reference, proxsuite), the weighted problem when the levels are
compatible, and the closed-form pseudo-inverse cascade on a fixed-base arm."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
from hierarchy_reference import reference_cascade
from wbid import problems
from wbid_helpers import HYQ_FEET, pin_model, random_hyq_state

# Relative agreement of a level's optimal cost with the reference's (proxsuite at eps 1e-11,
# each level polished on its active set: 8e-10 at worst on these 500 problems).
COST_TOL = 1e-8


def _level_costs(reports):
    return np.array([r.residual ** 2 + r.violation ** 2 for r in reports])


def _random_generic(rng):
    """A feasible hard set (x_f inside it) and 1-4 levels of random equality and band rows."""
    n = int(rng.integers(6, 25))
    hard = wbid.QpProblem()
    n_eq, n_in = int(rng.integers(0, 4)), int(rng.integers(0, 10))
    x_f = 0.05 * rng.standard_normal(n)
    hard.H, hard.g = np.zeros((n, n)), np.zeros(n)
    hard.A = rng.standard_normal((n_eq, n))
    hard.b = hard.A @ x_f
    hard.C = rng.standard_normal((n_in, n))
    hard.l, hard.u = -rng.uniform(0.5, 2, n_in), rng.uniform(0.5, 2, n_in)
    levels = []
    for k in range(int(rng.integers(1, 5))):
        level = wbid.HierarchyLevel()
        level.priority = k
        m, p = int(rng.integers(0, 5)), int(rng.integers(0, 4))
        level.E, level.e = rng.standard_normal((m, n)), 5 * rng.standard_normal(m)
        centre = 3 * rng.standard_normal(p)
        level.D, level.lower, level.upper = rng.standard_normal((p, n)), centre - 0.1, centre + 0.1
        level.slack_weight = rng.uniform(0.5, 2, p)
        levels.append(level)
    last = levels[-1]  # a regularisation at the last level, as the controller's
    last.E, last.e = np.vstack([last.E, 1e-3 * np.eye(n)]), np.concatenate([last.e, np.zeros(n)])
    return hard, levels


def _hard_violation(hard, x):
    return max(np.abs(hard.A @ x - hard.b).max(initial=0), (hard.C @ x - hard.u).max(initial=0),
               (hard.l - hard.C @ x).max(initial=0))


@pytest.fixture(scope="module")
def random_generic_problems():
    """500 random problems (seed 1) and the reference cascade's level costs (None where the
    reference did not converge), computed once for every backend below (the reference
    dominates the time and does not depend on the backend)."""
    rng = np.random.default_rng(1)
    out = []
    for _ in range(500):
        hard, levels = _random_generic(rng)
        try:
            _, costs = reference_cascade(hard, levels)
        except RuntimeError:  # the reference did not converge (counted below)
            costs = None
        out.append((hard, levels, costs))
    return out


@pytest.mark.parametrize("solver", ["auto", "daqp", "eiquadprog"])
def test_cascade_matches_an_independent_one_on_random_problems(random_generic_problems, solver):
    """500 problems, every level solved with each backend (the levels' active set uses the
    backend only as a fallback; before it, a backend alone failed on levels whose active rows
    were degenerate: 2 of 500 with eiquadprog, 21 with DAQP)."""
    cascade = wbid.HierarchySolver(solver)
    compared = 0
    for hard, levels, costs in random_generic_problems:
        status, x, reports = cascade.solve(hard, levels)
        assert status == wbid.QpStatus.Solved
        assert _hard_violation(hard, x) < 1e-9
        assert all(r.solved for r in reports)
        if costs is None:  # the reference did not converge (counted below)
            continue
        compared += 1
        np.testing.assert_allclose(_level_costs(reports), costs, rtol=COST_TOL, atol=1e-8)
    assert compared >= 450


def _degenerate(hard, rng):
    """The hard rows with dependent copies binding together: two rows repeated, their sum with
    the summed bounds, and three rows through one point (a vertex shared like a friction cone's
    apex): a working set then holds dependent rows."""
    n, C = hard.g.size, hard.C
    if C.shape[0] < 2:
        return None
    x_f = rng.standard_normal(n) * 0.05
    apex = rng.standard_normal((3, n))
    hard.C = np.vstack([C, C[:2], C[0] + C[1], apex])
    hard.l = np.concatenate([hard.l, hard.l[:2], [hard.l[0] + hard.l[1]], np.full(3, -np.inf)])
    hard.u = np.concatenate([hard.u, hard.u[:2], [hard.u[0] + hard.u[1]], apex @ x_f])
    return hard


def test_dependent_binding_rows_match_the_reference():
    """200 random problems whose hard rows include dependent copies (binding together when
    either binds): per-level costs equal to the reference's, the hard rows within 1e-9."""
    rng = np.random.default_rng(5)
    cascade = wbid.HierarchySolver("auto")
    compared = 0
    for _ in range(200):
        hard, levels = _random_generic(rng)
        if _degenerate(hard, rng) is None or hard.A.shape[0] and np.linalg.matrix_rank(hard.A) < hard.A.shape[0]:
            continue
        status, x, reports = cascade.solve(hard, levels)
        if status != wbid.QpStatus.Solved:  # the apex rows may exclude the equalities' solutions
            continue
        assert _hard_violation(hard, x) < 1e-9
        assert all(r.solved for r in reports)
        try:
            _, costs = reference_cascade(hard, levels)
        except RuntimeError:
            continue
        compared += 1
        np.testing.assert_allclose(_level_costs(reports), costs, rtol=COST_TOL, atol=1e-8)
    assert compared >= 100


def test_a_tolerance_keeps_the_levels_above_within_it(random_generic_problems):
    """tolerance τ: the final x keeps level 0's task values within τ (1 + |t|) of the exact
    cascade's (unique) optimal ones, level 1 does at least as well as when level 0 is exact (it
    has more room), and the hard constraints hold."""
    tau = 1e-3
    exact, loose = wbid.HierarchySolver("auto"), wbid.HierarchySolver("auto")
    loose.tolerance = tau
    checked = 0
    for hard, levels, _ in random_generic_problems[:120]:
        _, x0, r0 = exact.solve(hard, levels)
        status, x, r = loose.solve(hard, levels)
        assert status == wbid.QpStatus.Solved and _hard_violation(hard, x) < 1e-9
        if len(levels) < 2 or not all(rep.solved for rep in r0 + r):
            continue
        checked += 1
        E, t = levels[0].E, levels[0].E @ x0
        assert np.all(np.abs(E @ x - t) <= tau * (1 + np.abs(t)) + 1e-9)
        cost = _level_costs(r)
        assert cost[1] <= _level_costs(r0)[1] * (1 + 1e-7) + 1e-8
    assert checked > 50
    with pytest.raises(ValueError, match="tolerance"):
        exact.tolerance = -1.0
    settings = wbid.ControllerSettings()
    settings.hierarchy_tolerance = float("nan")
    with pytest.raises(ValueError, match="hierarchy_tolerance"):
        wbid.Controller(wbid.load_robot("hyq"), settings)


def _hyq_hierarchy(rng, formulation):
    """HyQ on 3 or 4 feet: CoM ≻ trunk ≻ swing foot (and a random band) ≻ posture."""
    n_feet = int(rng.integers(3, 5))
    robot, ctrl, q0, com = problems.hyq_standing(formulation, "auto", n_feet=n_feet)
    com.priority = 0
    com.set_reference(np.array([0.0, 0.0, 0.58]) + 0.05 * rng.uniform(-1, 1, 3))
    ctrl.task("trunk").priority = 1
    ctrl.task("posture").priority = 3
    if n_feet == 3:
        swing = wbid.FrameTask(robot, HYQ_FEET[-1], name="swing", type=wbid.FrameTaskType.Position,
                               kp=200.0, kd=30.0)
        swing.set_reference(np.array([0.37, -0.3, 0.05]) + 0.1 * rng.uniform(-1, 1, 3))
        ctrl.add_task(swing, priority=2)
    A = rng.standard_normal((2, robot.nv))
    centre = rng.standard_normal(2)
    ctrl.add_task(wbid.BandTask(robot, "band", A, centre - 0.5, centre + 0.5), priority=int(rng.integers(0, 4)))
    lo, hi = q0[7:] - 0.3, q0[7:] + 0.3
    ctrl.add_task(wbid.JointRangeTask(robot, "range", [], lo, hi, dt=0.1), priority=int(rng.integers(1, 4)))
    q, v = random_hyq_state(robot, rng, q0, joint_spread=0.15, vel_spread=0.3)
    return robot, ctrl, q, v


def _talos_hierarchy(rng, formulation):
    """Talos on two soles: CoM ≻ a hand out of reach ≻ posture."""
    robot, ctrl, q0, com = problems.talos_standing(formulation, "auto")
    com.priority = 0
    hand = wbid.FrameTask(robot, "gripper_left_joint", name="hand", type=wbid.FrameTaskType.Position,
                          kp=100.0, kd=20.0) if robot.has_frame("gripper_left_joint") else None
    if hand is not None:
        hand.set_reference(np.array([0.6, 0.4, 1.0]) + 0.2 * rng.uniform(-1, 1, 3))
        ctrl.add_task(hand, priority=1)
    ctrl.task("posture").priority = 2
    q = q0.copy()
    q[7:] += 0.05 * rng.uniform(-1, 1, robot.nq - 7)
    v = 0.2 * rng.uniform(-1, 1, robot.nv)
    return robot, ctrl, q, v


@pytest.mark.parametrize("formulation", ["reduced", "full"])
@pytest.mark.parametrize("make", [_hyq_hierarchy, _talos_hierarchy], ids=["hyq", "talos"])
def test_controller_levels_match_the_reference(make, formulation):
    rng = np.random.default_rng(7)
    compared = 0
    for _ in range(3):
        robot, ctrl, q, v = make(rng, formulation)
        assert ctrl.hierarchical
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        levels = ctrl.hierarchy_levels()
        assert [r.priority for r in sol.levels] == [lv.priority for lv in levels]
        ours = _level_costs(sol.levels)
        # Both backends' cascades agree (the levels' active set is the backends' fallback only);
        # the reference where it converges (often not: the rows span 1e-8 … 1e4 in scale).
        for backend in ("daqp", "eiquadprog"):
            _, _, reports = wbid.HierarchySolver(backend).solve(ctrl.qp, levels)
            np.testing.assert_allclose(_level_costs(reports), ours, rtol=1e-9, atol=1e-9)
        try:
            _, costs = reference_cascade(ctrl.qp, levels, eps=1e-9, slack=1e-9, max_iter=200)
        except RuntimeError:
            costs = None
        if costs is not None:
            compared += 1
            np.testing.assert_allclose(ours, costs, rtol=COST_TOL, atol=1e-8 * (1 + max(costs)))
        # The hard constraints hold: the dynamics M q̈ + h = Sᵀ τ + J_cᵀ F, the torque limits.
        st = ctrl.state
        residual = st.M @ sol.qdd + st.h - _contact_wrench(ctrl, robot, sol)
        residual[6:] -= sol.tau
        assert np.abs(residual).max() < 1e-9 * (1 + np.abs(st.h).max())
        assert np.all(sol.tau <= ctrl.torque_limits.tau_max + 1e-9)
        assert np.all(sol.tau >= ctrl.torque_limits.tau_min - 1e-9)
    assert compared >= 1


def _contact_wrench(ctrl, robot, sol):
    """J_cᵀ F of the active contacts (each named by its frame), F their net forces or wrenches."""
    out = np.zeros(robot.nv)
    for name in ctrl.contact_names:
        F = ctrl.contact_force(name)
        out += ctrl.state.frame_jacobian(robot.frame_id(name))[: len(F)].T @ F
    return out


def test_a_lower_level_never_changes_a_higher_one():
    rng = np.random.default_rng(3)
    for _ in range(10):
        robot, ctrl, q, v = _hyq_hierarchy(rng, "reduced")
        ctrl.task("range").priority = 3  # with the posture, the lowest level
        base = ctrl.step(q, v).levels
        posture = ctrl.task("posture")
        posture.kp = 50.0 * rng.uniform(0.1, 2)
        posture.weight = 10 ** rng.uniform(-3, 1)
        posture.set_reference(q[7:] + 0.3 * rng.uniform(-1, 1, robot.na))
        ctrl.task("range").set_range(q[7:] - rng.uniform(0.01, 0.5), q[7:] + rng.uniform(0.01, 0.5))
        changed = ctrl.step(q, v).levels
        low = {3}
        for a, b in zip(base, changed):
            if a.priority in low or b.priority in low:
                continue
            assert abs(a.residual - b.residual) <= 1e-9 * (1 + a.residual)
            assert abs(a.violation - b.violation) <= 1e-9 * (1 + a.violation)


def _arm(formulation="reduced"):
    robot = wbid.load_robot("panda")
    s = problems.settings(formulation, "auto", acceleration_regularization=0.0, torque_limits=False)
    return robot, wbid.Controller(robot, s)


def test_compatible_levels_give_the_weighted_solution():
    """A hand position ≻ a posture of every joint whose reference acceleration meets the hand
    task too: every level is met exactly, by the hierarchy as by the weighted problem."""
    robot, ctrl = _arm()
    rng = np.random.default_rng(0)
    q = np.array([0.3, -0.5, 0.4, -2.0, 0.2, 1.8, 0.8] + [0.0] * (robot.nq - 7))
    v = 0.3 * rng.uniform(-1, 1, robot.nv)
    hand = wbid.FrameTask(robot, "panda_hand", type=wbid.FrameTaskType.Position, kp=100.0, kd=20.0)
    hand.set_reference(np.array([0.4, 0.1, 0.5]), np.eye(3))
    posture = wbid.PostureTask(robot, weight=1.0, kp=10.0, kd=5.0)
    posture.set_reference(rng.uniform(-1, 1, robot.na))
    ctrl.add_task(hand, priority=0)
    ctrl.add_task(posture, priority=1)
    meets_hand = ctrl.step(q, v).qdd  # the hand met, the posture as near as it can be
    posture.set_reference(q[7:] if robot.nq > robot.nv else q, v, meets_hand)  # now compatible
    hierarchy = ctrl.step(q, v)
    assert ctrl.hierarchical and hierarchy.ok
    assert hierarchy.levels[0].residual < 1e-8 and hierarchy.levels[1].residual < 1e-8
    posture.priority = 0
    weighted = ctrl.step(q, v)
    assert not ctrl.hierarchical and weighted.ok
    np.testing.assert_allclose(hierarchy.qdd, weighted.qdd, atol=1e-8 * (1 + np.abs(weighted.qdd).max()))


def test_equality_levels_equal_the_pseudo_inverse_cascade():
    """Hand ≻ posture of every joint on a fixed-base arm: q̈ = J⁺ b₁ + N₁ (q̈_p − J⁺ b₁) in the
    null space N₁ = I − J⁺J, with J and J̇q̇ from Pinocchio."""
    robot, ctrl = _arm()
    model = pin_model("panda")
    rng = np.random.default_rng(5)
    hand = wbid.FrameTask(robot, "panda_hand", type=wbid.FrameTaskType.Position, kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=1.0, kp=10.0, kd=5.0)
    ctrl.add_task(hand, priority=0)
    ctrl.add_task(posture, priority=1)
    for _ in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = 0.5 * rng.uniform(-1, 1, model.nv)
        x_des = np.array([0.3, 0.0, 0.5]) + 0.2 * rng.uniform(-1, 1, 3)
        hand.set_reference(x_des, np.eye(3))
        q_des = rng.uniform(-1, 1, model.nq)
        posture.set_reference(q_des)
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        data = model.createData()
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        fid = model.getFrameId("panda_hand")
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        x = data.oMf[fid].translation
        xd = J @ v
        b1 = 100.0 * (x_des - x) - 20.0 * xd - drift
        qdd_p = 10.0 * (q_des - q) - 5.0 * v
        J_pinv = np.linalg.pinv(J)
        N1 = np.eye(model.nv) - J_pinv @ J
        qdd = J_pinv @ b1 + N1 @ (qdd_p - J_pinv @ b1)
        np.testing.assert_allclose(sol.qdd, qdd, atol=1e-8 * (1 + np.abs(qdd).max()))


def test_priority_api_and_errors():
    robot, ctrl, q0, com = problems.hyq_standing("reduced", "auto")
    assert not ctrl.hierarchical
    with pytest.raises(ValueError, match="priority"):
        com.priority = -1
    ctrl.task("posture").priority = 2
    assert ctrl.hierarchical
    sol = ctrl.step(q0, np.zeros(robot.nv))
    assert sol.ok and [r.priority for r in sol.levels] == [0, 2]
    assert all(r.solved and r.time > 0 for r in sol.levels)
    with pytest.raises(ValueError, match="lower <= upper"):
        wbid.BandTask(robot, "bad", np.zeros((1, robot.nv)), np.array([1.0]), np.array([0.0]))
    with pytest.raises(ValueError, match="size"):
        wbid.JointRangeTask(robot, "bad", [], np.zeros(3), np.ones(3))
    with pytest.raises(ValueError, match="'lf_kfe_joint' is selected twice"):
        wbid.JointRangeTask(robot, "twice", ["lf_kfe_joint", "lf_kfe_joint"], np.zeros(2), np.ones(2))
    ctrl.task("posture").priority = 0
    assert not ctrl.hierarchical and ctrl.step(q0, np.zeros(robot.nv)).levels == []


def test_talos_reach_keeps_the_com_with_priorities():
    """examples/talos_reach.py, 0.5 s: the hand out of reach drags the CoM of the weighted
    controller; with CoM ≻ torso ≻ hand ≻ posture the CoM stays put and the hand still moves."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / "talos_reach.py"
    spec = importlib.util.spec_from_file_location("talos_reach", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    weighted, strict = example.simulate(False, 0.5), example.simulate(True, 0.5)
    assert weighted["failed"] is None and strict["failed"] is None
    assert strict["com_err"].max() < 1e-3
    assert weighted["com_err"][-1] > 20 * strict["com_err"].max() and weighted["com_err"][-1] > 0.01
    assert strict["hand_err"][-1] < strict["hand_err"][0] - 0.2  # it reached as far as balance allows
