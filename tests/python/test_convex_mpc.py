"""The convex MPC (wbid.ConvexMpc, issue 13) against an independent build and solve of the same
problem: the single-rigid-body model of its header written again in numpy (discretized, simulated
step by step, condensed into H and g), solved by proxsuite (another QP solver); then the plan's
physics: the weight carried, the friction pyramids, no force in the air."""

import math

import numpy as np
import pytest

import wbid
from wbid.gait import GAITS, Gait, GaitSchedule
from wbid.trot_mpc import MpcParams

proxsuite = pytest.importorskip("proxsuite")

MASS, INERTIA, MU, FMAX = 15.0, np.diag([0.1, 0.25, 0.3]), 0.6, 300.0
FEET = np.array([[0.19, 0.12, 0.0], [0.19, -0.12, 0.0], [-0.19, 0.12, 0.0], [-0.19, -0.12, 0.0]]).T
WEIGHTS = np.array([2.0, 3.0, 1.0, 4.0, 5.0, 50.0, 0.5, 0.6, 0.7, 1.0, 2.0, 3.0])


def make(horizon=8, dt=0.03, solver="daqp", force_weight=1e-5):
    s = wbid.ConvexMpcSettings()
    s.horizon, s.dt, s.mass, s.inertia, s.mu, s.max_normal_force = horizon, dt, MASS, INERTIA, MU, FMAX
    s.state_weights, s.force_weight, s.solver = WEIGHTS, force_weight, solver
    return wbid.ConvexMpc(4, s), s


def problem(s, rng):
    """A trotting state: moving at 0.6 m/s, a little rolled, pitched and yawed, spinning."""
    x0 = np.concatenate([[0.03, -0.02, 0.4], [0.0, 0.01, 0.3], [0.1, -0.2, 0.3], [0.6, 0.05, -0.1]])
    xref = np.zeros((12, s.horizon))
    for k in range(s.horizon):
        xref[:, k] = [0, 0, 0.4 + 0.2 * (k + 1) * s.dt, 0.6 * (k + 1) * s.dt, 0, 0.3, 0, 0, 0.2, 0.6, 0, 0]
    sched = GaitSchedule(GAITS["trot"], {0: "LF", 1: "RF", 2: "LH", 3: "RH"})
    contacts = sched.contact_table(0.13, s.dt, s.horizon).astype(float)
    feet = FEET + rng.uniform(-0.02, 0.02, FEET.shape) * [[1], [1], [0]]
    return x0, xref, contacts, feet


def numpy_model(s, x0, xref, feet):
    """(A_d, [B_k]) of the header's model, x = [rpy, p, omega, v, -g]: the continuous one written
    out (about the state's CoM p_0, with the weight's moment m g e_z x (p - p_0)) and discretized
    for forces held over each step by the matrix exponential of [[A, B], [0, 0]] dt (scipy), not
    by the finite sums the C++ uses."""
    from scipy.linalg import expm

    c, sn = math.cos(x0[2]), math.sin(x0[2])
    Rz = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    I_inv = np.linalg.inv(Rz @ INERTIA @ Rz.T)
    p0 = x0[3:6]

    def skew(r):
        return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])

    A = np.zeros((13, 13))
    A[0:3, 6:9] = Rz.T
    A[3:6, 9:12] = np.eye(3)
    A[11, 12] = 1.0
    # ω̇ = I⁻¹ m g e_z x (p - p_0), the gravity state x_13 = -g carrying the constant part
    A[6:9, 3:6] = I_inv @ skew([0, 0, 1]) * MASS * s.gravity
    A[6:9, 12] = I_inv @ skew([0, 0, 1]) @ p0 * MASS  # times x_13 = -g: -I⁻¹ m g e_z x p_0
    B = np.zeros((13, 12))
    for i in range(4):
        B[6:9, 3 * i:3 * i + 3] = I_inv @ skew(feet[:, i] - p0)
        B[9:12, 3 * i:3 * i + 3] = np.eye(3) / MASS
    M = np.zeros((25, 25))
    M[:13, :13], M[:13, 13:] = A, B
    E = expm(M * s.dt)
    return E[:13, :13], [E[:13, 13:]] * s.horizon


def rollout(A, Bs, x0, U, g):
    x = np.append(x0, -g)
    out = []
    for k, B in enumerate(Bs):
        x = A @ x + B @ U[:, k]
        out.append(x[:12].copy())
    return np.array(out).T


def test_condensed_qp_is_the_model_written_again():
    mpc, s = make()
    rng = np.random.default_rng(0)
    x0, xref, contacts, feet = problem(s, rng)
    assert mpc.solve(x0, xref, contacts, feet)
    A, Bs = numpy_model(s, x0, xref, feet)
    N, nU = s.horizon, 12 * s.horizon
    # the cost as a function of U, by simulation: J(U) = sum ||x_k - xref_k||^2_W + w ||U||^2
    def cost(U):
        X = rollout(A, Bs, x0, U.reshape(N, 12).T, s.gravity)
        return float(np.sum(WEIGHTS[:, None] * (X - xref) ** 2) + s.force_weight * U @ U)
    qp = mpc.qp
    H, g = np.asarray(qp.H), np.asarray(qp.g)
    c0 = cost(np.zeros(nU))
    down = np.repeat(contacts.reshape(-1) > 0.5, 3)  # the forces of the feet in contact
    assert 0 < down.sum() < nU
    for _ in range(5):  # a quadratic: J(U) = J(0) + g.U + U.H.U / 2 exactly (no force in the air)
        U = rng.normal(0, 50, nU) * down
        assert cost(U) == pytest.approx(c0 + g @ U + 0.5 * U @ H @ U, rel=1e-10)
    # a foot in the air: its forces decoupled (a unit block of H, g = 0: the optimum puts 0 there)
    air = ~down
    np.testing.assert_array_equal(H[np.ix_(air, air)], np.eye(air.sum()))
    assert np.all(H[np.ix_(air, down)] == 0) and np.all(g[air] == 0)
    # the forces' constraints: pyramids and bounds for the feet in contact, void in the air
    C, lo, up = np.asarray(qp.C), np.asarray(qp.l), np.asarray(qp.u)
    rows_down = np.repeat(contacts.reshape(-1) > 0.5, 5)
    assert C.shape == (5 * 4 * N, nU)
    assert np.all(lo[4::5][contacts.reshape(-1) > 0.5] == 0.0) and np.all(np.isneginf(lo[0::5]))  # f_z >= 0
    assert np.all(up[4::5][contacts.reshape(-1) > 0.5] == FMAX)
    assert np.all(np.isinf(up[~rows_down])) and np.all(np.isneginf(lo[~rows_down]))
    # the plan's predicted states are the model's rollout of its forces
    np.testing.assert_allclose(mpc.predicted_states, rollout(A, Bs, x0, np.asarray(mpc.forces), s.gravity),
                               atol=1e-9)


@pytest.mark.parametrize("solver", ["daqp", "eiquadprog"])
def test_the_plan_is_proxsuites_solution_of_the_same_qp(solver):
    mpc, s = make(solver=solver)
    x0, xref, contacts, feet = problem(s, np.random.default_rng(1))
    assert mpc.solve(x0, xref, contacts, feet)
    qp = mpc.qp
    ref = proxsuite.proxqp.dense.solve(np.asarray(qp.H), np.asarray(qp.g), None, None, np.asarray(qp.C),
                                       np.asarray(qp.l), np.asarray(qp.u), eps_abs=1e-10)
    U = np.asarray(mpc.forces).T.reshape(-1)
    np.testing.assert_allclose(U, ref.x, atol=1e-5 * np.abs(ref.x).max())


def test_the_plan_carries_the_weight_inside_the_pyramids():
    mpc, s = make(horizon=10)
    x0 = np.zeros(12)
    x0[5] = 0.3
    xref = np.tile(x0[:, None], (1, s.horizon))
    contacts = np.ones((s.horizon, 4))
    contacts[:, 1] = contacts[:, 2] = 0.0  # a trot's diagonal pair up
    assert mpc.solve(x0, xref, contacts, FEET)
    F = np.asarray(mpc.forces).reshape(4, 3, s.horizon)
    assert np.all(F[[1, 2]] == pytest.approx(0.0, abs=1e-9))  # no force in the air
    fz = F[:, 2, :]
    assert np.all(fz >= -1e-9) and np.all(fz <= FMAX + 1e-9)
    assert np.all(np.abs(F[:, :2, :]) <= MU * fz[:, None, :] + 1e-9)
    # holding the pose: the forces carry the weight, on average over the horizon and at once
    assert fz.sum(axis=0).mean() == pytest.approx(MASS * s.gravity, rel=5e-2)
    assert fz[:, 0].sum() == pytest.approx(MASS * s.gravity, rel=1e-2)


def test_bad_settings_and_inputs_are_refused():
    s = wbid.ConvexMpcSettings()
    for field, bad in (("horizon", 0), ("dt", 0.0), ("mass", -1.0), ("mu", 0.0), ("solver", "nosuch")):
        t = wbid.ConvexMpcSettings()
        setattr(t, field, bad)
        with pytest.raises(ValueError):
            wbid.ConvexMpc(4, t)
    t = wbid.ConvexMpcSettings()
    t.inertia = np.diag([1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="inertia"):
        wbid.ConvexMpc(4, t)
    mpc = wbid.ConvexMpc(4, s)
    with pytest.raises(ValueError, match="x_ref"):
        mpc.solve(np.zeros(12), np.zeros((12, 3)), np.ones((s.horizon, 4)), FEET)
    with pytest.raises(ValueError, match="non-finite"):
        mpc.solve(np.full(12, np.nan), np.zeros((12, s.horizon)), np.ones((s.horizon, 4)), FEET)


def _rotation(w, dt):
    """exp([w dt]x) by Rodrigues' formula."""
    th = float(np.linalg.norm(w)) * dt
    if th == 0.0:
        return np.eye(3)
    k = w / np.linalg.norm(w)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


def test_closed_loop_trot_in_place_on_the_rigid_body_keeps_it_upright():
    """The MPC re-planned every 10 ms on a rigid body simulated at 1 ms (Newton-Euler, exact
    rotations, forces held between solves), trotting in place (its horizon one 0.3 s period) from
    0.05 rad of roll and 1 cm of lateral offset: both die out. (Without the weight's moment about
    the moving CoM in the model, the roll diverged to 1.9 rad within 2.4 s.)"""
    _, s = make(horizon=10, dt=0.03, force_weight=1e-5)
    s.state_weights = np.array(MpcParams.state_weights)  # the trot's defaults
    mpc = wbid.ConvexMpc(4, s)
    trot = GAITS["trot"]
    sched = GaitSchedule(Gait("trot", 0.3, 0.5, trot.offsets), {0: "LF", 1: "RF", 2: "LH", 3: "RH"})
    R = _rotation(np.array([1.0, 0, 0]), 0.05)
    p, w, v = np.array([0.0, 0.01, 0.3]), np.zeros(3), np.zeros(3)
    xref = np.zeros((12, s.horizon))
    xref[5] = 0.3
    dt, worst_roll, worst_y = 1e-3, 0.0, 0.0
    for tick in range(3000):
        t = tick * dt
        if tick % 10 == 0:
            rpy = [math.atan2(R[2, 1], R[2, 2]), -math.asin(R[2, 0]), math.atan2(R[1, 0], R[0, 0])]
            assert mpc.solve(np.concatenate([rpy, p, w, v]), xref, sched.contact_table(t, s.dt, s.horizon).astype(float), FEET)
            u = np.asarray(mpc.forces)[:, 0].reshape(4, 3)
        on = [i in sched.stance(t) for i in range(4)]
        force = sum(u[i] for i in range(4) if on[i])
        torque = sum(np.cross(FEET[:, i] - p, u[i]) for i in range(4) if on[i])
        Iw = R @ INERTIA @ R.T
        w = w + dt * np.linalg.solve(Iw, torque - np.cross(w, Iw @ w))
        v = v + dt * (force / MASS + np.array([0, 0, -s.gravity]))
        p = p + dt * v
        R = _rotation(w, dt) @ R
        worst_y = max(worst_y, abs(p[1]))
        if t > 1.0:
            worst_roll = max(worst_roll, abs(math.atan2(R[2, 1], R[2, 2])))
    assert worst_roll < 3e-3  # from 0.05 rad
    assert worst_y < 0.015 and abs(p[1]) < 5e-3  # from 1 cm, no drift away
    assert abs(p[2] - 0.3) < 5e-3
