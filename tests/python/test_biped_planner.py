"""The biped planner (wbid.gait.BipedPlanner) and its ZMP preview control, against independent
references: a batch least-squares solve of the same cost, the cart-table's ZMP of the planned CoM,
the footstep geometry."""

import math

import numpy as np
import pytest

from wbid.gait import BipedParams, BipedPlanner
from wbid.gait.preview_control import cart_table, plan_com, preview_gains
from wbid.gait.support import edge_distances

FEET = {"L": np.array([0.0, 0.085, 0.0]), "R": np.array([0.0, -0.085, 0.0])}
COM = np.array([0.01, 0.0, 0.87])
SOLE = (0.2, 0.13)


def planner(**kw):
    return BipedPlanner(["L", "R"], FEET, COM, BipedParams(**kw), sole_size=SOLE)


def test_preview_control_is_the_batch_least_squares_optimum():
    """The preview controller minimises sum Q (zmp - r)^2 + R u^2 over an infinite horizon (its
    preview plus the tail of a reference that stays); a long batch least squares of the same
    cost (numpy lstsq, states by the model's powers) must agree on the first part of the
    horizon, away from the batch's end."""
    dt, h, r = 0.01, 0.8, 1e-6
    K = 600
    t = np.arange(1, K + 1) * dt
    ref = np.where(t < 1.0, 0.0, np.where(t < 2.0, 0.1, -0.05))
    plan = plan_com(np.concatenate([[0.0], ref]), np.zeros(3), dt, h, preview_time=2.5, r=r)

    A, B, C = cart_table(dt, h)
    # zmp_k = C A^k x0 + sum_{j<k} C A^(k-1-j) B u_j, x0 = 0
    G = np.zeros((K, K))
    powers = [np.eye(3)]
    for _ in range(K):
        powers.append(A @ powers[-1])
    for k in range(1, K + 1):
        for j in range(k):
            G[k - 1, j] = C @ powers[k - 1 - j] @ B
    M = np.vstack([G, math.sqrt(r) * np.eye(K)])
    u = np.linalg.lstsq(M, np.concatenate([ref, np.zeros(K)]), rcond=None)[0]
    n = 250  # 2.5 s of the 6 s batch: the batch's end is 3.5 s away
    scale = np.max(np.abs(u[:n]))
    assert np.max(np.abs(plan.u[:n, 0] - u[:n])) < 1e-9 * scale  # 5e-12 measured


def test_preview_gains_make_a_stable_closed_loop():
    A, B, C = cart_table(0.005, 0.87)
    K, G, _ = preview_gains(A, B, C, 320)
    assert np.max(np.abs(np.linalg.eigvals(A - np.outer(B, K)))) < 1.0
    assert abs(G[-1]) < 1e-3 * abs(G[0])  # the preview's weights vanish: its horizon suffices


def test_footsteps_alternate_and_end_side_by_side():
    pl = planner(distance=1.0, step_length=0.2)
    p = pl.params
    assert p.n_steps == 6 and p.step_length == pytest.approx(0.2)
    swings = [ph for ph in pl.phases if ph.kind == "swing"]
    assert [ph.foot for ph in swings] == ["L", "R", "L", "R", "L", "R"]
    x = [ph.foot_end[0] for ph in swings]
    np.testing.assert_allclose(x, [0.2, 0.4, 0.6, 0.8, 1.0, 1.0], atol=1e-12)
    for ph in swings:  # each foot keeps its lateral offset
        assert ph.foot_end[1] == pytest.approx(FEET[ph.foot][1])
        assert ph.duration == pytest.approx(p.single_support_duration)
    final = pl.final_footholds
    np.testing.assert_allclose(final["L"][:2], [1.0, 0.085], atol=1e-12)
    np.testing.assert_allclose(final["R"][:2], [1.0, -0.085], atol=1e-12)
    assert pl.duration == pytest.approx(p.initial_dwell_duration + 6 * p.step_duration
                                        + p.double_support_duration + p.final_dwell_duration)


def test_turning_footsteps_follow_the_arc():
    yaw_rate = 0.2
    pl = planner(n_steps=8, step_length=0.15, yaw_rate=yaw_rate)
    dpsi = yaw_rate * pl.params.step_duration
    for ph in (ph for ph in pl.phases if ph.kind == "swing"):
        k = min(ph.step + 1, pl.n_cycles)
        c, psi = pl.pose(k)
        assert psi == pytest.approx(k * dpsi)
        off = np.array([-math.sin(psi), math.cos(psi)]) * FEET[ph.foot][1]
        np.testing.assert_allclose(ph.foot_end[:2], c + off, atol=1e-12)
        assert ph.yaw_end == pytest.approx(psi)
    # the path's chords: step_length long
    steps = np.diff([pl.pose(k)[0] for k in range(pl.n_cycles + 1)], axis=0)
    np.testing.assert_allclose(np.linalg.norm(steps, axis=1), 0.15, atol=1e-12)


def test_planned_zmp_stays_on_the_stance_sole_and_the_com_ends_over_the_feet():
    """The cart-table ZMP of the planned CoM (c - h / g c'') against the support polygon of the
    soles in stance, at every ms; the plan is C2 (no jump of position, velocity, acceleration)."""
    pl = planner(distance=1.0)
    h = COM[2]
    prev = None
    margins = []
    for t in np.arange(0.0, pl.duration, 0.001):
        ref = pl.reference(t)
        zmp = ref.com_pos[:2] - h / 9.81 * ref.com_acc[:2]
        margins.append(np.min(edge_distances(zmp, ref.support_polygon)))
        state = np.concatenate([ref.com_pos, ref.com_vel, ref.com_acc])
        if prev is not None:
            assert np.max(np.abs(state - prev)[:6]) < 2e-3 and np.max(np.abs(state - prev)[6:]) < 0.05
        prev = state
        assert ref.com_pos[2] == COM[2]
    assert min(margins) > 0.05  # of the 0.065 m half width
    end = pl.reference(pl.duration)
    assert np.linalg.norm(end.com_pos[:2] - [1.0, 0.0]) < 0.02
    assert np.linalg.norm(end.com_vel) < 0.01


def test_loads_ramp_to_zero_at_lift_off_and_from_zero_at_touchdown():
    pl = planner(n_steps=4)
    ds = [ph for ph in pl.phases if ph.kind == "double_support"]
    eps = 1e-6
    for ph in ds:
        start, end = pl.reference(ph.t0 + eps), pl.reference(ph.t1 - eps)
        if ph.foot is not None:  # lifts at the end of this double support
            assert start.load[ph.foot] == pytest.approx(1.0) and end.load[ph.foot] < 1e-3
        if ph.loading is not None:  # landed at its start
            assert start.load[ph.loading] < 1e-3 and end.load[ph.loading] == pytest.approx(1.0)
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    mid = pl.reference(0.5 * (swing.t0 + swing.t1))
    assert mid.stance == {"R"} and mid.swing_foot == "L" and mid.load["L"] == 0.0
    assert mid.swing_pos[2] > 0.04 and mid.swing_yaw[0] == 0.0


@pytest.mark.parametrize("kw, message", [
    (dict(n_steps=1), "n_steps"),
    (dict(single_support_duration=0.0), "single_support_duration"),
    (dict(distance=float("inf")), "finite"),
    (dict(distance=1.0, step_length=0.0), "step_length"),
    (dict(step_height=-0.1), "step_height"),
])
def test_bad_parameters_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        planner(**kw)


def test_two_feet_are_required():
    with pytest.raises(ValueError, match="two distinct feet"):
        BipedPlanner(["L"], FEET, COM)
    with pytest.raises(ValueError, match="misses"):
        BipedPlanner(["L", "X"], FEET, COM)


def test_recover_replans_from_the_measured_state_and_steps():
    """A re-plan at 1.0 s (standing) from a CoM moving at 0.3 m/s: the new CoM reference starts
    at the measured position and velocity, the stepping foot lands on the given foothold at the
    end of its swing, the plan ends standing over the new feet; earlier times keep the old plan."""
    pl = planner(n_steps=0)
    before = pl.reference(0.5)
    com, vel = np.array([0.03, 0.01, COM[2]]), np.array([0.3, 0.05, 0.0])
    foothold = np.array([0.25, 0.085, 0.0])
    pl.recover(1.0, com, vel, "L", foothold, double_support=0.1, single_support=0.35)
    start = pl.reference(1.0)
    np.testing.assert_allclose(start.com_pos[:2], com[:2], atol=1e-12)
    np.testing.assert_allclose(start.com_vel[:2], vel[:2], atol=1e-12)
    np.testing.assert_allclose(pl.reference(0.5).com_pos, before.com_pos, atol=1e-15)
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    assert swing.foot == "L" and swing.t0 == pytest.approx(1.1) and swing.duration == pytest.approx(0.35)
    land = pl.reference(swing.t1 - 1e-9)
    np.testing.assert_allclose(land.swing_pos, foothold, atol=1e-6)
    end = pl.reference(pl.duration)
    np.testing.assert_allclose(end.com_pos[:2], [0.125 + COM[0], 0.0], atol=0.02)
    assert np.linalg.norm(end.com_vel) < 0.01
    mid = 0.5 * (swing.t0 + swing.t1)
    with pytest.raises(ValueError, match="cannot step now"):
        pl.recover(mid, com, vel, "L", foothold)  # where the foot is: unknown
    with pytest.raises(ValueError, match="cannot step now"):
        pl.recover(mid, com, vel, "R", foothold, foot_position=np.zeros(3))  # R stands
    # re-aimed mid-swing: put down from where it is at the new foothold in 0.2 s
    air, new = np.array([0.12, 0.085, 0.04]), np.array([0.32, 0.1, 0.0])
    pl.recover(mid, com, vel, "L", new, single_support=0.2, foot_position=air)
    np.testing.assert_allclose(pl.reference(mid).swing_pos, air, atol=1e-12)
    np.testing.assert_allclose(pl.reference(mid + 0.2 - 1e-9).swing_pos, new, atol=1e-6)
    assert pl.reference(mid + 0.2 + 1e-6).stance == {"L", "R"}


def test_push_recovery_steps_ahead_and_never_crosses_the_legs():
    from wbid.gait.biped_push_recovery import BipedPushRecovery

    pl = planner(n_steps=0)
    rec = BipedPushRecovery(pl)
    ref = pl.reference(1.0)
    w = pl.omega
    # ξ 0.15 m ahead and a little left of the stance (right) foot
    xi = np.array([0.15, 0.02])
    foot = rec.stepping_foot(xi, ref)
    assert foot == "L"
    com = np.array([0.0, 0.0, COM[2]])
    out = rec.update(1.0, ref, com, np.append((xi - com[:2]) * w, 0.0), {})
    assert out is not None and rec.summary()["push_steps"] == 1
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    p = rec.params
    err = xi - (ref.com_pos[:2] + ref.com_vel[:2] / w)  # ξ's error (the plan stands still)
    ahead = err[0] * math.exp(w * (p.double_support + p.single_support))
    assert ahead > p.max_step  # the error as the pendulum grows it, then clipped to max_step
    step = swing.foot_end[:2] - FEET["L"][:2]
    assert np.linalg.norm(step) == pytest.approx(p.max_step, abs=1e-12)
    assert step[1] > 0.0  # sideways: outwards by ξ's error, as it is
    assert step[1] == pytest.approx(err[1] * p.max_step / math.hypot(ahead, err[1]), abs=1e-9)
    # during a swing it does not react (in_swing off)
    walk = planner(n_steps=2)
    sw = next(ph for ph in walk.phases if ph.kind == "swing")
    r_sw = walk.reference(0.5 * (sw.t0 + sw.t1))
    assert BipedPushRecovery(walk).update(r_sw.t, r_sw, com, np.array([2.0, 0.0, 0.0]), {}) is None
    # a capture point towards the other side: the right foot steps, outwards
    pl2 = planner(n_steps=0)
    foot2 = BipedPushRecovery(pl2).stepping_foot(np.array([0.0, -0.3]), pl2.reference(1.0))
    assert foot2 == "R"
