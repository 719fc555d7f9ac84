"""Tests of the pure-numpy crawl gait planner (wbid.gait)."""

import math

import numpy as np
import pytest

from wbid.gait import (
    CrawlParams,
    CrawlPlanner,
    chebyshev_center,
    edge_distances,
    inside_with_margin,
    quintic,
    safe_com_target,
    smooth_ramp,
    support_polygon,
    swing_trajectory,
)
from wbid.gait.trajectories import QUINTIC_MAX_ACC, QUINTIC_MAX_JERK, QUINTIC_MAX_VEL

ORDER = ["LH", "LF", "RH", "RF"]
HYQ_FEET = {
    "LF": np.array([0.37, 0.33, 0.0]),
    "RF": np.array([0.37, -0.33, 0.0]),
    "LH": np.array([-0.37, 0.33, 0.0]),
    "RH": np.array([-0.37, -0.33, 0.0]),
}
HYQ_COM = np.array([0.0, 0.0, 0.6])
DT = 1e-3
TOL = 1e-9


def hyq_params(**kw):
    base = dict(
        step_length=0.1,
        step_height=0.08,
        swing_duration=0.5,
        com_shift_duration=0.6,
        unload_duration=0.1,
        load_duration=0.1,
        com_margin=0.04,
        n_cycles=2,
        initial_dwell_duration=0.3,
    )
    base.update(kw)
    return CrawlParams(**base)


def make_planner(feet=None, com=None, **kw):
    return CrawlPlanner(ORDER, feet or HYQ_FEET, HYQ_COM if com is None else com, hyq_params(**kw))


def sample(planner, dt=DT):
    ts = np.arange(0.0, planner.duration + 0.5 * dt, dt)
    return ts, [planner.reference(t) for t in ts]


def other_feet_xy(phase, foot):
    return np.array([phase.footholds[n][:2] for n in ORDER if n != foot])


@pytest.fixture(scope="module")
def straight():
    pl = make_planner()
    ts, refs = sample(pl)
    return pl, ts, refs


# --------------------------------------------------------------------------- trajectories


def test_quintic_endpoints_and_clamp():
    p0, p1, T = np.array([0.0, 1.0, -2.0]), np.array([1.0, 3.0, 0.5]), 0.7
    for t, expected in [(-1.0, p0), (0.0, p0), (T, p1), (5.0, p1)]:
        p, v, a = quintic(p0, p1, T, t)
        np.testing.assert_allclose(p, expected, atol=1e-15)
        np.testing.assert_allclose(v, 0.0, atol=1e-15)
        np.testing.assert_allclose(a, 0.0, atol=1e-15)
    p, v, a = quintic(p0, p1, T, T / 2)
    np.testing.assert_allclose(p, 0.5 * (p0 + p1))
    np.testing.assert_allclose(v, 1.875 * (p1 - p0) / T)  # peak velocity at mid time
    np.testing.assert_allclose(a, 0.0, atol=1e-12)
    # scalar input works too
    p, v, a = quintic(1.0, 2.0, 1.0, 0.5)
    assert np.ndim(p) == 0 and float(p) == pytest.approx(1.5)
    with pytest.raises(ValueError):
        quintic(0.0, 1.0, 0.0, 0.0)


def test_quintic_derivatives_consistent():
    p0, p1, T, h = np.array([0.2, -0.1]), np.array([-0.3, 0.4]), 0.6, 1e-6
    for t in np.linspace(0.01, T - 0.01, 13):
        p, v, a = quintic(p0, p1, T, t)
        pp, vp, _ = quintic(p0, p1, T, t + h)
        pm, vm, _ = quintic(p0, p1, T, t - h)
        np.testing.assert_allclose((pp - pm) / (2 * h), v, atol=1e-7)
        np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=1e-5)


def test_swing_trajectory_shape():
    p0, p1, h, T = np.array([-0.37, 0.33, 0.0]), np.array([-0.27, 0.33, 0.0]), 0.08, 0.5
    p, v, a = swing_trajectory(p0, p1, h, T, 0.0)
    np.testing.assert_allclose(p, p0, atol=1e-15)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)
    p, v, a = swing_trajectory(p0, p1, h, T, T)
    np.testing.assert_allclose(p, p1, atol=1e-15)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)
    p, v, _ = swing_trajectory(p0, p1, h, T, T / 2)
    assert p[2] == pytest.approx(h, abs=1e-15)
    assert v[2] == pytest.approx(0.0, abs=1e-15)
    zs = [swing_trajectory(p0, p1, h, T, t)[0][2] for t in np.linspace(0, T, 2001)]
    assert max(zs) <= h + 1e-15 and min(zs) >= -1e-15
    # C2 across the apex (the two vertical quintics join at rest)
    e = 1e-9
    pl, vl, al = swing_trajectory(p0, p1, h, T, T / 2 - e)
    pr, vr, ar = swing_trajectory(p0, p1, h, T, T / 2 + e)
    np.testing.assert_allclose(pl, pr, atol=1e-12)
    np.testing.assert_allclose(vl, vr, atol=1e-7)
    np.testing.assert_allclose(al, ar, atol=1e-5)


def test_swing_trajectory_uneven_heights():
    p0, p1 = np.array([0.0, 0.0, 0.02]), np.array([0.1, 0.0, 0.05])
    zs = [swing_trajectory(p0, p1, 0.08, 0.4, t)[0][2] for t in np.linspace(0, 0.4, 4001)]
    assert max(zs) == pytest.approx(0.05 + 0.08, abs=1e-12)
    assert zs[0] == pytest.approx(0.02) and zs[-1] == pytest.approx(0.05)


def test_smooth_ramp():
    T = 0.1
    assert smooth_ramp(-0.1, T) == 0.0 and smooth_ramp(0.0, T) == 0.0
    assert smooth_ramp(T, T) == 1.0 and smooth_ramp(1.0, T) == 1.0
    assert smooth_ramp(T / 2, T) == pytest.approx(0.5)
    vals = np.array([smooth_ramp(t, T) for t in np.linspace(0, T, 1001)])
    assert np.all(np.diff(vals) >= 0) and vals.min() >= 0 and vals.max() <= 1
    h = 1e-6  # zero slope at both ends
    assert smooth_ramp(h, T) / h < 1e-6
    assert (1.0 - smooth_ramp(T - h, T)) / h < 1e-6
    assert smooth_ramp(0.5, 0.0) == 1.0 and smooth_ramp(-0.5, 0.0) == 0.0


# --------------------------------------------------------------------------- support


def test_support_polygon_hull_ccw():
    pts = np.array([[1, 1], [0, 0], [0.5, 0.5], [1, 0], [0, 1], [0.5, 0.0]], dtype=float)
    hull = support_polygon(pts)
    assert len(hull) == 4
    assert {tuple(p) for p in hull} == {(0, 0), (1, 0), (1, 1), (0, 1)}
    x, y = hull[:, 0], hull[:, 1]
    signed_area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert signed_area == pytest.approx(1.0)  # CCW
    # 3-D points accepted, z ignored
    hull3 = support_polygon(np.c_[pts, np.ones(len(pts))])
    np.testing.assert_allclose(hull3, hull)


def test_edge_distances_and_inside():
    square = [[1, 1], [0, 0], [1, 0], [0, 1]]  # unordered on purpose
    np.testing.assert_allclose(edge_distances([0.5, 0.5], square), 0.5)
    d = edge_distances([0.2, 0.5], square)
    assert d.min() == pytest.approx(0.2)
    assert edge_distances([1.5, 0.5], square).min() == pytest.approx(-0.5)
    assert inside_with_margin([0.5, 0.5], square, 0.5)
    assert inside_with_margin([0.2, 0.5], square, 0.2)
    assert not inside_with_margin([0.2, 0.5], square, 0.21)
    assert not inside_with_margin([1.5, 0.5], square, 0.0)
    with pytest.raises(ValueError):
        edge_distances([0, 0], [[0, 0], [1, 1]])


def test_chebyshev_center_triangle_is_incenter():
    tri = np.array([[0.37, 0.33], [0.37, -0.33], [-0.37, -0.33]])
    c, r = chebyshev_center(tri)
    a = np.linalg.norm(tri[1] - tri[2])
    b = np.linalg.norm(tri[0] - tri[2])
    cc = np.linalg.norm(tri[0] - tri[1])
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    area = 0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0])
    assert r == pytest.approx(2 * area / (a + b + cc))
    np.testing.assert_allclose(c, (a * tri[0] + b * tri[1] + cc * tri[2]) / (a + b + cc))
    np.testing.assert_allclose(edge_distances(c, tri), r)


def test_safe_com_target():
    tri = np.array([[0.37, 0.33], [0.37, -0.33], [-0.37, -0.33]])
    m = 0.04
    inside = np.array([0.2, -0.1])
    np.testing.assert_allclose(safe_com_target(tri, inside, m), inside)
    rng = np.random.default_rng(0)
    # brute force: grid of feasible points, the margin measured here, independently of wbid.gait
    # (distance to each edge line of the counter-clockwise triangle, vectorised: 15 s point by
    # point through inside_with_margin; a sample of the grid checks that the two agree)
    gx, gy = np.meshgrid(np.linspace(-0.4, 0.4, 321), np.linspace(-0.4, 0.4, 321))
    grid = np.c_[gx.ravel(), gy.ravel()]

    def cross(u, w):  # z of the 2-D cross product
        return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]

    ccw = tri if cross(tri[1] - tri[0], tri[2] - tri[0]) > 0 else tri[::-1]
    dist = np.stack([cross(b - a, grid - a) / np.linalg.norm(b - a)
                     for a, b in zip(ccw, np.roll(ccw, -1, axis=0))], axis=1)
    feasible = grid[dist.min(axis=1) >= m - TOL]
    assert len(feasible) > 1000
    sample = slice(None, None, 53)
    assert [inside_with_margin(g, tri, m) for g in grid[sample]] == list(dist[sample].min(axis=1) >= m - TOL)
    for pref in [np.zeros(2), np.array([-0.5, 0.5]), np.array([0.6, 0.0]), np.array([0.0, -0.6])] + list(
        rng.uniform(-0.6, 0.6, size=(6, 2))
    ):
        q = safe_com_target(tri, pref, m)
        assert edge_distances(q, tri).min() >= m - TOL
        best = np.min(np.linalg.norm(feasible - pref, axis=1))
        assert np.linalg.norm(q - pref) <= best + 1e-12
        assert np.linalg.norm(q - pref) >= best - 0.004  # grid resolution
    # vertex case: far beyond a corner -> shrunk corner, two edges active
    q = safe_com_target(tri, [1.0, -1.0], m)
    assert np.sum(np.abs(edge_distances(q, tri) - m) < 1e-9) == 2
    with pytest.raises(ValueError):
        safe_com_target(tri, [0, 0], 0.5)


# --------------------------------------------------------------------------- planner structure


def test_phase_sequence(straight):
    pl, _, _ = straight
    phases = pl.phases
    assert phases[0].t0 == 0.0 and phases[0].kind == "dwell"
    for a, b in zip(phases[:-1], phases[1:]):
        assert a.t1 == b.t0 and a.t1 > a.t0
    assert pl.duration == phases[-1].t1
    swings = [ph for ph in phases if ph.kind == "swing"]
    assert [ph.foot for ph in swings] == ORDER * 2
    body = [ph.kind for ph in phases[1:-1]]
    assert body == ["com_shift", "unload", "swing", "load"] * 8
    assert phases[-1].kind == "com_shift"
    expected = 0.3 + 2 * 4 * (0.6 + 0.1 + 0.5 + 0.1) + 0.6
    assert pl.duration == pytest.approx(expected)
    assert pl.cycle_duration == pytest.approx(5.2)


def test_com_inside_triangle_with_margin_before_liftoff(straight):
    pl, _, _ = straight
    m = pl.params.com_margin
    n_checked = 0
    for ph in pl.phases:
        if ph.kind in ("unload", "swing", "load"):
            tri = other_feet_xy(ph, ph.foot)
            for t in (ph.t0, 0.5 * (ph.t0 + ph.t1), ph.t1 - 1e-6):
                ref = pl.reference(t)
                assert edge_distances(ref.com_pos[:2], tri).min() >= m - TOL
            n_checked += 1
        if ph.kind == "swing":  # CoM at rest at lift-off
            ref = pl.reference(ph.t0)
            np.testing.assert_allclose(ref.com_vel, 0.0, atol=1e-12)
            np.testing.assert_allclose(ref.com_acc, 0.0, atol=1e-12)
    assert n_checked == 3 * 8


def test_com_always_inside_current_support_with_margin(straight):
    pl, _, refs = straight
    m = pl.params.com_margin
    for ref in refs[::5]:
        assert edge_distances(ref.com_pos[:2], ref.support_polygon).min() >= m - TOL


def com_jerk_bounds(pl):
    V = A = J = 0.0
    for ph in pl.phases:
        if ph.kind == "com_shift":
            D, T = np.linalg.norm(ph.com_end - ph.com_start), ph.duration
            V = max(V, QUINTIC_MAX_VEL * D / T)
            A = max(A, QUINTIC_MAX_ACC * D / T**2)
            J = max(J, QUINTIC_MAX_JERK * D / T**3)
    return V, A, J


def check_c2(pl, refs, dt=DT):
    P = np.array([r.com_pos for r in refs])
    Vs = np.array([r.com_vel for r in refs])
    As = np.array([r.com_acc for r in refs])
    V, A, J = com_jerk_bounds(pl)
    assert J > 0
    slack = 1.0 + 1e-6
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() <= V * dt * slack + 1e-15
    assert np.linalg.norm(np.diff(Vs, axis=0), axis=1).max() <= A * dt * slack + 1e-15
    assert np.linalg.norm(np.diff(As, axis=0), axis=1).max() <= J * dt * slack + 1e-15
    # self-consistency: position increments match the velocity (trapezoid rule)
    fd = np.diff(P, axis=0) / dt
    np.testing.assert_allclose(fd, 0.5 * (Vs[1:] + Vs[:-1]), atol=A * dt + 1e-12)
    fdv = np.diff(Vs, axis=0) / dt
    np.testing.assert_allclose(fdv, 0.5 * (As[1:] + As[:-1]), atol=J * dt + 1e-12)
    # constant height
    np.testing.assert_allclose(P[:, 2], HYQ_COM[2], atol=1e-15)
    np.testing.assert_allclose(Vs[:, 2], 0.0, atol=1e-15)


def test_com_reference_c2(straight):
    pl, _, refs = straight
    check_c2(pl, refs)
    # exact continuity across every phase boundary
    for ph in pl.phases[1:]:
        a, b = pl.reference(ph.t0 - 1e-9), pl.reference(ph.t0)
        np.testing.assert_allclose(a.com_pos, b.com_pos, atol=1e-9)
        np.testing.assert_allclose(a.com_vel, b.com_vel, atol=1e-7)
        np.testing.assert_allclose(a.com_acc, b.com_acc, atol=1e-6)


def test_swing_foot_reference(straight):
    pl, _, _ = straight
    L, h = pl.params.step_length, pl.params.step_height
    last = {n: HYQ_FEET[n].copy() for n in ORDER}
    for ph in pl.phases:
        if ph.kind != "swing":
            continue
        np.testing.assert_allclose(ph.foot_start, last[ph.foot], atol=1e-15)
        np.testing.assert_allclose(ph.foot_end, last[ph.foot] + [L, 0, 0], atol=1e-12)
        start, end = pl.reference(ph.t0), pl.reference(ph.t1 - 1e-12)
        assert start.swing_foot == ph.foot and end.swing_foot == ph.foot
        np.testing.assert_allclose(start.swing_pos, ph.foot_start, atol=1e-12)
        np.testing.assert_allclose(start.swing_vel, 0.0, atol=1e-9)
        np.testing.assert_allclose(end.swing_pos, ph.foot_end, atol=1e-9)
        np.testing.assert_allclose(end.swing_vel, 0.0, atol=1e-9)
        np.testing.assert_allclose(end.swing_acc, 0.0, atol=1e-6)
        np.testing.assert_allclose(start.foot_targets[ph.foot], ph.foot_end)
        apex = pl.reference(0.5 * (ph.t0 + ph.t1))
        assert apex.swing_pos[2] == pytest.approx(h, abs=1e-12)
        zs = [pl.reference(t).swing_pos[2] for t in np.linspace(ph.t0, ph.t1, 501)[:-1]]
        assert max(zs) <= h + 1e-12
        # after landing the foothold is the new position
        after = pl.reference(ph.t1)
        assert after.phase.kind == "load"
        np.testing.assert_allclose(after.foot_targets[ph.foot], ph.foot_end)
        last[ph.foot] = ph.foot_end.copy()


def test_loads_and_stance(straight):
    pl, _, refs = straight
    prev = None
    for ref in refs:
        ph = ref.phase
        for n in ORDER:
            assert 0.0 <= ref.load[n] <= 1.0
            if n != ph.foot:
                assert ref.load[n] == 1.0
                assert n in ref.stance
        if ph.kind == "swing":
            assert ref.load[ph.foot] == 0.0
            assert ref.stance == set(ORDER) - {ph.foot}
            assert ref.swing_foot == ph.foot and ref.swing_pos is not None
            assert len(ref.support_polygon) == 3
        else:
            assert ref.stance == set(ORDER)
            assert ref.swing_foot is None and ref.swing_pos is None and ref.swing_vel is None
            assert len(ref.support_polygon) == 4
        if ph.kind in ("dwell", "com_shift"):
            assert all(v == 1.0 for v in ref.load.values())
        if prev is not None:  # smooth ramps: bounded change per ms
            ramp = min(pl.params.unload_duration, pl.params.load_duration)
            for n in ORDER:
                assert abs(ref.load[n] - prev.load[n]) <= 1.875 * DT / ramp + 1e-12
        prev = ref
    # ramp ends
    unload = next(ph for ph in pl.phases if ph.kind == "unload")
    assert pl.reference(unload.t0).load[unload.foot] == 1.0
    assert pl.reference(unload.t1 - 1e-12).load[unload.foot] == pytest.approx(0.0, abs=1e-9)
    load = next(ph for ph in pl.phases if ph.kind == "load")
    assert pl.reference(load.t0).load[load.foot] == 0.0
    assert pl.reference(load.t1 - 1e-12).load[load.foot] == pytest.approx(1.0, abs=1e-9)


def test_forward_distance_after_n_cycles():
    for n in (1, 3):
        pl = make_planner(n_cycles=n)
        final = pl.final_footholds
        for name in ORDER:
            np.testing.assert_allclose(final[name], HYQ_FEET[name] + [n * 0.1, 0, 0], atol=TOL)
        end = pl.reference(pl.duration)
        np.testing.assert_allclose(end.com_pos, HYQ_COM + [n * 0.1, 0, 0], atol=TOL)
        np.testing.assert_allclose(end.com_vel, 0.0, atol=1e-12)
        assert end.heading == 0.0


def test_reference_clamped_outside_plan(straight):
    pl, _, _ = straight
    np.testing.assert_allclose(pl.reference(-1.0).com_pos, HYQ_COM)
    end = pl.reference(pl.duration + 10.0)
    np.testing.assert_allclose(end.com_pos, pl.reference(pl.duration).com_pos)
    assert end.t == pl.duration


def test_initial_com_offset_is_kept():
    com = HYQ_COM + [0.03, 0.01, 0.0]
    pl = make_planner(com=com, n_cycles=2)
    np.testing.assert_allclose(pl.reference(pl.duration).com_pos, com + [0.2, 0, 0], atol=TOL)
    np.testing.assert_allclose(pl.reference(0.0).com_pos, com)


def test_initial_heading_walks_along_heading():
    psi = math.pi / 2
    R = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    feet = {n: R @ p for n, p in HYQ_FEET.items()}
    pl = CrawlPlanner(ORDER, feet, HYQ_COM, hyq_params(n_cycles=2), initial_heading=psi)
    for n in ORDER:
        np.testing.assert_allclose(pl.final_footholds[n], feet[n] + [0, 0.2, 0], atol=TOL)
    np.testing.assert_allclose(pl.reference(pl.duration).com_pos, HYQ_COM + [0, 0.2, 0], atol=TOL)


# --------------------------------------------------------------------------- params


def test_forward_speed_sets_step_length():
    pl = make_planner(forward_speed=0.025, step_length=0.5)
    assert pl.params.step_length == pytest.approx(0.025 * 5.2)
    assert pl.average_speed == pytest.approx(0.025)
    assert pl.params.swing_duration == 0.5


def test_distance_sets_cycles():
    pl = make_planner(distance=0.35, n_cycles=99)
    assert pl.n_cycles == 4 and pl.params.step_length == pytest.approx(0.0875)
    np.testing.assert_allclose(pl.reference(pl.duration).com_pos, HYQ_COM + [0.35, 0, 0], atol=TOL)
    pl = make_planner(distance=0.3)
    assert pl.n_cycles == 3 and pl.params.step_length == pytest.approx(0.1)


def test_distance_and_speed_scale_durations():
    pl = make_planner(distance=0.5, forward_speed=0.02)  # nominal step 0.104 -> 5 cycles of 0.1
    assert pl.n_cycles == 5
    assert pl.params.step_length == pytest.approx(0.1)
    assert pl.average_speed == pytest.approx(0.02)
    assert pl.params.swing_duration == pytest.approx(0.5 * 0.1 / 0.104)
    np.testing.assert_allclose(pl.reference(pl.duration).com_pos, HYQ_COM + [0.5, 0, 0], atol=TOL)


def test_invalid_params():
    with pytest.raises(ValueError):
        make_planner(swing_duration=0.0)
    with pytest.raises(ValueError):
        make_planner(distance=0.3, forward_speed=-0.1)
    with pytest.raises(ValueError, match="margin"):
        make_planner(com_margin=0.3)  # larger than the support-triangle inradius
    with pytest.raises(ValueError):
        CrawlPlanner(ORDER[:3], HYQ_FEET, HYQ_COM, hyq_params())


# --------------------------------------------------------------------------- turning


def test_yaw_rate_turns_heading_and_footholds():
    yaw_rate, n = 0.05, 3
    pl = make_planner(yaw_rate=yaw_rate, n_cycles=n)
    dpsi = yaw_rate * pl.cycle_duration
    assert pl.heading_step == pytest.approx(dpsi)
    end = pl.reference(pl.duration)
    assert end.heading == pytest.approx(n * dpsi, abs=1e-12)
    # footholds moved rigidly: rotated by n*dpsi
    final = pl.final_footholds
    v0 = HYQ_FEET["LF"][:2] - HYQ_FEET["LH"][:2]
    v1 = final["LF"][:2] - final["LH"][:2]
    ang = math.atan2(v1[1], v1[0]) - math.atan2(v0[1], v0[0])
    assert ang == pytest.approx(n * dpsi, abs=1e-12)
    for a in ORDER:
        for b in ORDER:
            assert np.linalg.norm(final[a] - final[b]) == pytest.approx(np.linalg.norm(HYQ_FEET[a] - HYQ_FEET[b]))
    # CoM follows the chord path: step_length per cycle along the mid-cycle heading
    expected = HYQ_COM[:2] + sum(0.1 * np.array([math.cos((k + 0.5) * dpsi), math.sin((k + 0.5) * dpsi)]) for k in range(n))
    np.testing.assert_allclose(end.com_pos[:2], expected, atol=TOL)
    np.testing.assert_allclose(pl.pose(n)[0], expected, atol=TOL)
    # still safe and smooth while turning
    ts, refs = sample(pl)
    check_c2(pl, refs)
    H = np.array([r.heading for r in refs])
    assert np.all(np.diff(H) >= -1e-15)  # monotonic heading (positive yaw rate)
    for ph in pl.phases:
        if ph.kind == "swing":
            ref = pl.reference(ph.t0)
            assert inside_with_margin(ref.com_pos[:2], other_feet_xy(ph, ph.foot), pl.params.com_margin)
            assert ref.heading == pytest.approx(ph.heading_end)


def test_turn_in_place():
    pl = make_planner(step_length=0.0, yaw_rate=-0.04, n_cycles=2)
    end = pl.reference(pl.duration)
    assert end.heading == pytest.approx(-0.04 * pl.cycle_duration * 2)
    np.testing.assert_allclose(end.com_pos, HYQ_COM, atol=TOL)
    centroid = np.mean([pl.final_footholds[n] for n in ORDER], axis=0)
    np.testing.assert_allclose(centroid[:2], 0.0, atol=TOL)


# --------------------------------------------------------------------------- touchdown events


def test_early_touchdown_shortens_swing_and_updates_foothold():
    pl = make_planner()
    duration0 = pl.duration
    swing = next(ph for ph in pl.phases if ph.kind == "swing")  # LH, first cycle
    t_td = swing.t0 + 0.8 * swing.duration
    measured = pl.reference(t_td).swing_pos.copy()
    measured[2] = -0.005  # a bit lower than planned
    assert pl.touchdown(swing.foot, t_td, measured) is True
    assert pl.duration == pytest.approx(duration0 - 0.2 * swing.duration)
    ref = pl.reference(t_td)
    assert ref.phase.kind == "load" and ref.phase.foot == swing.foot
    assert ref.load[swing.foot] == 0.0 and swing.foot in ref.stance and ref.swing_foot is None
    np.testing.assert_allclose(ref.foot_targets[swing.foot], measured)
    before = pl.reference(t_td - 1e-6)
    assert before.phase.kind == "swing" and before.swing_foot == swing.foot
    # repeated report is ignored
    assert pl.touchdown(swing.foot, t_td + 0.01, measured) is False
    # the next LH step starts from the measured foothold and adds one step
    swings = [ph for ph in pl.phases if ph.kind == "swing" and ph.foot == swing.foot]
    assert len(swings) == 2
    np.testing.assert_allclose(swings[1].foot_start, measured)
    np.testing.assert_allclose(swings[1].foot_end, measured + [0.1, 0, 0], atol=1e-12)
    # guarantees still hold after re-planning
    ts, refs = sample(pl)
    check_c2(pl, refs)
    for ph in pl.phases:
        if ph.kind == "swing":
            ref = pl.reference(ph.t0)
            assert inside_with_margin(ref.com_pos[:2], other_feet_xy(ph, ph.foot), pl.params.com_margin)
    for a, b in zip(pl.phases[:-1], pl.phases[1:]):
        assert a.t1 == b.t0


def test_late_touchdown_delays_load():
    pl = make_planner()
    duration0 = pl.duration
    swings = [ph for ph in pl.phases if ph.kind == "swing"]
    swing = swings[1]  # LF
    load = pl.phase_at(swing.t1)
    assert load.kind == "load"
    t_td = load.t0 + 0.03
    pos = swing.foot_end + [0.01, 0.0, 0.0]
    assert pl.touchdown(swing.foot, t_td, pos)
    assert pl.duration == pytest.approx(duration0 + 0.03)
    before = pl.reference(t_td - 1e-6)
    assert before.phase.kind == "swing" and before.load[swing.foot] == 0.0
    np.testing.assert_allclose(before.swing_pos, swing.foot_end, atol=1e-12)  # held at the end point
    np.testing.assert_allclose(before.swing_vel, 0.0, atol=1e-12)
    ref = pl.reference(t_td)
    assert ref.phase.kind == "load" and ref.load[swing.foot] == 0.0
    assert pl.reference(t_td + pl.params.load_duration).load[swing.foot] == 1.0
    np.testing.assert_allclose(ref.foot_targets[swing.foot], pos)
    ts, refs = sample(pl)
    check_c2(pl, refs)


def test_touchdown_rejected_outside_swing():
    pl = make_planner()
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    with pytest.raises(ValueError):
        pl.touchdown(swing.foot, 0.1, np.zeros(3))  # during dwell
    with pytest.raises(ValueError):
        pl.touchdown("RF", swing.t0 + 0.1, np.zeros(3))  # RF is not swinging
