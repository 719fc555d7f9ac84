"""Push recovery of the crawl (wbid.gait.push_recovery): the capture-point detector and the step
adjustment on constructed states (closed forms, no simulation), the planner's re-plan, and one
simulated push that HyQ's fast crawl survives only with the recovery."""

import math

import numpy as np
import pytest

from wbid.gait import CrawlParams, CrawlPlanner, quintic
from wbid.gait.push_recovery import (
    PushRecoveryParams, adjusted_foothold, capture_point, detect, omega0, predicted_capture_point,
    step_helps,
)
from wbid.gait.trajectories import QuinticSegment, step_down_trajectory

G = 9.81
TRIANGLE = np.array([[0.4, 0.3], [-0.4, -0.3], [0.4, -0.3]])  # support of three feet (xy)


def test_capture_point_closed_form():
    w = omega0(0.5, G)
    assert w == pytest.approx(math.sqrt(G / 0.5))
    xi = capture_point([0.1, 0.0, 0.5], [0.0, 0.443, 0.0], w)
    assert xi == pytest.approx([0.1, 0.443 / math.sqrt(G / 0.5)])  # ≈ 0.1 m sideways
    with pytest.raises(ValueError, match="height"):
        omega0(0.0)


def test_detector_capture_error_threshold():
    p = PushRecoveryParams(capture_error=0.03, large_error=0.25)
    w = omega0(0.5, G)
    # on the hypotenuse (y = 0.75 x) of TRIANGLE, at rest in the reference; a sideways CoM
    # velocity v puts ξ outside by v / ω · 0.8 (the edge normal's y component)
    c = np.array([0.2, 0.15, 0.5])
    for v, expected in ((0.12, None), (0.15, "outside_polygon")):  # ξ − ξ_ref 27 mm, 34 mm
        xi = capture_point(c, [0.0, v, 0.0], w)
        assert detect(xi, c[:2], TRIANGLE, p) == expected
    # far inside the polygon: only a very large error reacts (the CoM PD can stop it there)
    c = np.array([0.3, -0.2, 0.5])
    for v, expected in ((1.0, None), (1.2, "large_error")):  # ξ − ξ_ref 226 mm, 271 mm
        xi = capture_point(c, [0.0, 0.0, 0.0], w) + np.array([-v / w, 0.0])
        assert detect(xi, c[:2], TRIANGLE, p) == expected


def test_detector_polygon_needs_an_error_too():
    p = PushRecoveryParams(capture_error=0.03, polygon_margin=0.0)
    n = np.array([-0.6, 0.8])  # outward unit normal of the hypotenuse
    on_edge = np.array([0.2, 0.15])
    outside = on_edge + 0.04 * n
    assert detect(outside, on_edge, TRIANGLE, p) == "outside_polygon"
    # the same error inside the polygon, or outside but close to the reference: no reaction
    assert detect(on_edge - 0.06 * n + 0.04 * n, on_edge - 0.06 * n, TRIANGLE, p) is None
    assert detect(outside, outside - 0.02 * n, TRIANGLE, p) is None


def test_step_helps_only_across_the_edge_the_foot_replaces():
    # lh lifted: stance lf, rh, rf; ξ leaving over the lf-rh diagonal (towards lh) or the front
    lf, rh, rf, lh = [0.37, 0.32], [-0.37, -0.32], [0.37, -0.32], [-0.37, 0.32]
    tri = np.array([lf, rh, rf])
    assert step_helps([0.0, 0.1], tri, lh + [0.02])
    assert not step_helps([0.45, 0.0], tri, lh + [0.02])  # a hind foot cannot catch that


def test_adjusted_foothold_closed_form():
    nominal = np.array([-0.05, 0.30, 0.02])  # a left foot (y > CoM's)
    com = np.array([0.2, 0.0, 0.55])
    # error forward 5 cm and outwards 10 cm: the foothold moves by exactly that
    got = adjusted_foothold(nominal, com, [0.25, 0.10], [0.2, 0.0], 0.0, 0.15)
    assert got == pytest.approx([0.0, 0.40, 0.02])
    # inwards (towards the CoM): the sideways part is dropped, the forward part kept
    got = adjusted_foothold(nominal, com, [0.25, -0.10], [0.2, 0.0], 0.0, 0.15)
    assert got == pytest.approx([0.0, 0.30, 0.02])
    # clipped per axis
    got = adjusted_foothold(nominal, com, [0.2 - 0.4, 0.5], [0.2, 0.0], 0.0, 0.15)
    assert got == pytest.approx([-0.20, 0.45, 0.02])
    # the same in a frame turned by 90°: world = R(90°) · heading-frame
    R = np.array([[0.0, -1.0], [1.0, 0.0]])
    nom_w = np.r_[com[:2] + R @ (nominal[:2] - com[:2]), 0.02]
    got = adjusted_foothold(nom_w, com, com[:2] + R @ [0.05, 0.10], com[:2], math.pi / 2, 0.15)
    assert got[:2] == pytest.approx(nom_w[:2] + R @ [0.05, 0.10])


def test_predicted_capture_point():
    assert predicted_capture_point([0.1, 0.2], [1.0, -2.0], 0.05) == pytest.approx([0.15, 0.1])
    assert predicted_capture_point([0.1, 0.2], [1.0, -2.0], -1.0) == pytest.approx([0.1, 0.2])


def test_quintic_segment_boundary_conditions_and_rest_to_rest():
    seg = QuinticSegment(1.0, 0.6, [0.0, 0.1, 0.5], [0.8, -0.2, 0.0], [1.0, 0.0, 0.0], [0.3, 0.0, 0.5])
    p, v, a = seg.at(1.0)
    assert p == pytest.approx([0.0, 0.1, 0.5]) and v == pytest.approx([0.8, -0.2, 0.0])
    assert a == pytest.approx([1.0, 0.0, 0.0])
    p, v, a = seg.at(1.6)
    assert p == pytest.approx([0.3, 0.0, 0.5]) and np.allclose(v, 0) and np.allclose(a, 0)
    h = 1e-6  # derivatives by finite differences
    pm, pp = seg.at(1.3 - h)[0], seg.at(1.3 + h)[0]
    assert (pp - pm) / (2 * h) == pytest.approx(seg.at(1.3)[1], abs=1e-6)
    # from rest it is the rest-to-rest quintic
    rest = QuinticSegment(0.0, 0.5, [0.0], [0.0], [0.0], [1.0])
    for t in (0.1, 0.25, 0.4):
        assert rest.at(t)[0] == pytest.approx(quintic([0.0], [1.0], 0.5, t)[0])


def test_step_down_holds_height_then_lands():
    p0, p1 = np.array([0.0, 0.3, 0.09]), np.array([0.05, 0.45, 0.02])
    assert step_down_trajectory(p0, p1, 0.1, 0.03)[0][2] == pytest.approx(0.09)  # held
    p, v, _ = step_down_trajectory(p0, p1, 0.1, 0.1)
    assert p == pytest.approx(p1) and np.allclose(v, 0)


def _planner():
    feet = {"lh": [-0.37, 0.32, 0.02], "lf": [0.37, 0.32, 0.02], "rh": [-0.37, -0.32, 0.02],
            "rf": [0.37, -0.32, 0.02]}
    return CrawlPlanner(list(feet), feet, [0.0, 0.0, 0.55],
                        CrawlParams(step_length=0.15, n_cycles=2, swing_duration=0.25,
                                    com_shift_duration=0.25, unload_duration=0.05, load_duration=0.05))


def _contiguous(planner):
    ph = planner.phases
    return all(abs(a.t1 - b.t0) < 1e-12 for a, b in zip(ph, ph[1:]))


def test_recover_during_a_swing_steps_and_replans():
    pl = _planner()
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    t = swing.t0 + 0.5 * swing.duration
    com, vel = np.array([0.05, 0.06, 0.55]), np.array([0.0, 0.9, 0.0])
    foot_now = pl.reference(t).swing_pos
    foothold = swing.foot_end + np.array([0.0, 0.15, 0.0])
    pl.recover(t, com, vel, [0.05, 0.2], 0.6, foot_position=foot_now, foothold=foothold,
               touchdown_duration=0.12)
    ref = pl.reference(t)
    # the CoM reference starts at the measured state (nothing for the PD to fight)
    assert ref.com_pos[:2] == pytest.approx(com[:2]) and ref.com_vel[:2] == pytest.approx(vel[:2])
    assert ref.swing_pos == pytest.approx(foot_now)
    end = pl.reference(t + 0.12 - 1e-9)
    assert end.swing_pos == pytest.approx(foothold, abs=1e-6)
    assert pl.reference(t + 0.12).phase.kind == "load"
    rest = pl.reference(t + 0.6)
    assert rest.com_pos[:2] == pytest.approx([0.05, 0.2]) and np.allclose(rest.com_vel, 0)
    assert _contiguous(pl)
    # the foot's next step starts from the adjusted foothold (its heading-frame offset kept)
    nxt = [ph for ph in pl.phases if ph.kind == "swing" and ph.foot == swing.foot][-1]
    assert nxt.foot_start == pytest.approx(foothold)
    assert nxt.foot_end == pytest.approx(foothold + [0.15, 0.0, 0.0])
    # a second reaction during that recovery swing re-aims it without restarting it
    t2 = t + 0.05
    pl.recover(t2, com, vel, [0.05, 0.25], 0.6, foot_position=foot_now, foothold=foothold + [0, 0.05, 0])
    again = pl.reference(t2).phase
    assert again.kind == "swing" and again.t0 == pytest.approx(t) and again.direct_swing
    assert again.foot_end == pytest.approx(foothold + [0, 0.05, 0])


def test_recover_in_stance_restarts_the_step():
    pl = _planner()
    shift = [ph for ph in pl.phases if ph.kind == "com_shift"][1]
    t = shift.t0 + 0.1
    pl.recover(t, [0.1, 0.0, 0.55], [0.3, 0.0, 0.0], [0.15, 0.0], 0.5)
    ph = pl.reference(t).phase
    assert ph.kind == "com_shift" and ph.resume_step == shift.step
    after = pl.phase_at(t + 0.5)
    assert after.kind == "com_shift" and after.step == shift.step
    assert pl.phases[-1].t1 > pl.duration - 1e-9 and _contiguous(pl)


def test_push_falls_without_recovery_survives_with_it():
    """HyQ's fast crawl, 1000 N for 0.1 s sideways at mid-swing of the left hind foot, towards
    it: measured boundaries 850 N without the recovery (925 N falls), 1231 N with it (1300 N
    falls; the whole walk plus 1.5 s of final dwell). The recovered walk is checked up to
    3.5 s (the push ends at 1.04 s, the CoM is at rest again by 1.7 s)."""
    from wbid.sim.disturbances import Push
    from wbid.walk import run_walk

    gait = dict(swing_duration=0.25, com_shift_duration=0.25, unload_duration=0.05,
                load_duration=0.05)
    out = {}
    for recovery in (False, True):
        push = Push(magnitude=1000.0, duration=0.1, direction="towards_foot", foot="lh_foot",
                    phase=0.5, swing_index=0)
        r = run_walk("hyq", distance=0.15, progress=False, gait_overrides=gait,
                     disturbances=[push], push_recovery=recovery,
                     max_time=3.5 if recovery else None)
        out[recovery] = r.summary
    assert out[False]["fell"]
    assert not out[True]["fell"], out[True]["fall_reason"]
    assert out[True]["push_steps"] >= 1 and out[True]["push_reactions"] >= 1


def test_recover_that_cannot_replan_leaves_the_plan_unchanged():
    pl = _planner()
    swing = next(ph for ph in pl.phases if ph.kind == "swing")
    before = [(ph.kind, ph.t0, ph.t1) for ph in pl.phases]
    t = swing.t0 + 0.5 * swing.duration
    on_rh = np.array(pl.initial_feet["rh"])  # lh put onto rh: the next triangles are degenerate
    with pytest.raises(ValueError):
        pl.recover(t, [0.0, 0.0, 0.55], [0.0, 0.5, 0.0], [0.0, 0.0], 0.6,
                   foot_position=pl.reference(t).swing_pos, foothold=on_rh)
    assert [(ph.kind, ph.t0, ph.t1) for ph in pl.phases] == before
