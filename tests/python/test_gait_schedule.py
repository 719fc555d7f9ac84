"""Periodic gaits (wbid.gait.schedule) and Raibert footholds (wbid.gait.footholds) against closed
forms: each foot's stance fraction and timing, the pairs of a trot / pace / bound, the contact
table, the legs found from the feet's places; the foothold's terms one by one."""

import math

import numpy as np
import pytest

from wbid.gait import GAITS, Gait, GaitSchedule, leg_names, raibert_foothold

HYQ_FEET = {"lf_foot": [0.37, 0.33, 0.0], "rf_foot": [0.37, -0.33, 0.0],
            "lh_foot": [-0.37, 0.33, 0.0], "rh_foot": [-0.37, -0.33, 0.0]}
LEGS = {"lf_foot": "LF", "rf_foot": "RF", "lh_foot": "LH", "rh_foot": "RH"}


def test_legs_from_the_feet_places():
    assert leg_names({f: np.array(p) for f, p in HYQ_FEET.items()}) == LEGS
    with pytest.raises(ValueError, match="four feet"):
        leg_names({"a": [0, 0, 0]})


@pytest.mark.parametrize("name, pairs", [
    ("trot", ({"lf_foot", "rh_foot"}, {"rf_foot", "lh_foot"})),
    ("pace", ({"lf_foot", "lh_foot"}, {"rf_foot", "rh_foot"})),
    ("bound", ({"lf_foot", "rf_foot"}, {"lh_foot", "rh_foot"})),
])
def test_gait_pairs_and_stance_fraction(name, pairs):
    g = GAITS[name]
    s = GaitSchedule(g, LEGS, t0=0.3)
    ts = 0.3 + np.arange(0, 4 * g.period, 1e-3)
    for foot in LEGS:
        frac = np.mean([s.in_stance(foot, t) for t in ts])
        assert frac == pytest.approx(g.duty, abs=2e-3)
    for t in ts[::17]:
        stance = s.stance(t)
        for pair in pairs:  # a pair's feet are down and up together
            assert len(pair & stance) in (0, 2)
    # at t0 the first pair (offset 0) has just touched down, the other is half a period on
    assert pairs[0] <= s.stance(0.3)
    first = next(iter(pairs[0]))
    assert s.time_to_lift_off(first, 0.3) == pytest.approx(g.stance_duration)
    assert s.time_to_touchdown(first, 0.3) == pytest.approx(g.period)


def test_swing_timing():
    g = Gait("slow trot", 0.8, 0.6, {"LF": 0.0, "RH": 0.0, "RF": 0.5, "LH": 0.5})
    s = GaitSchedule(g, LEGS)
    # LF: stance [0, 0.48), swing [0.48, 0.8)
    assert s.in_stance("lf_foot", 0.47) and not s.in_stance("lf_foot", 0.49)
    assert s.swing_progress("lf_foot", 0.64) == pytest.approx(0.5)
    assert s.swing_progress("lf_foot", 0.2) == 0.0
    assert s.time_to_touchdown("lf_foot", 0.64) == pytest.approx(0.16)
    assert s.time_to_lift_off("lf_foot", 0.1) == pytest.approx(0.38)
    assert s.time_to_lift_off("lf_foot", 0.6) == pytest.approx(0.68)  # the next cycle's
    # RF half a period later: stance [0.4, 0.88)
    assert not s.in_stance("rf_foot", 0.39) and s.in_stance("rf_foot", 0.41)
    table = s.contact_table(0.01, 0.04, 40)  # samples off the phase boundaries
    assert table.shape == (40, 4)
    np.testing.assert_array_equal(table[:20], table[20:])  # periodic: 0.8 s = 20 samples
    assert table[:, list(LEGS).index("lf_foot")].sum() == 2 * 12  # 0.48 s of 0.8 in 40 x 0.04 s
    assert math.isinf(GaitSchedule(GAITS["stand"], LEGS).time_to_lift_off("lf_foot", 1.0))


@pytest.mark.parametrize("kw, message", [
    (dict(period=0.0, duty=0.5), "period"),
    (dict(period=0.5, duty=0.0), "duty"),
    (dict(period=0.5, duty=1.2), "duty"),
])
def test_gait_validation(kw, message):
    with pytest.raises(ValueError, match=message):
        Gait("bad", offsets={"LF": 0, "RF": 0, "LH": 0, "RH": 0}, **kw)
    with pytest.raises(ValueError, match="no phase offset"):
        Gait("bad", 0.5, 0.5, {"LF": 0.0})
    with pytest.raises(ValueError, match="unknown leg"):
        GaitSchedule(GAITS["trot"], {"x": "XX"})


def test_raibert_foothold_terms():
    hip, h, T = np.array([0.3, 0.2, 0.55]), 0.5, 0.25
    k = math.sqrt(h / 9.81)
    # at rest: under the hip, on the ground
    np.testing.assert_allclose(raibert_foothold(hip, [0, 0], [0, 0], T, h, ground_height=0.01),
                               [0.3, 0.2, 0.01], atol=1e-15)
    # at the commanded speed: half the stance's travel ahead of the hip's touchdown place
    v = np.array([0.8, 0.0])
    p = raibert_foothold(hip, v, v, T, h, time_to_touchdown=0.1)
    np.testing.assert_allclose(p[:2], hip[:2] + 0.1 * v + 0.5 * T * v, atol=1e-15)
    # a velocity error (a push sideways) moves it by sqrt(h/g) of the error
    p2 = raibert_foothold(hip, v + [0, 0.3], v, T, h, time_to_touchdown=0.1)
    np.testing.assert_allclose(p2[:2] - p[:2], [0.0, k * 0.3], atol=1e-15)
    # turning left at speed: the centripetal term points right of the motion (v x w)
    p3 = raibert_foothold(hip, v, v, T, h, time_to_touchdown=0.1, yaw_rate_cmd=1.0)
    np.testing.assert_allclose(p3[:2] - p[:2], 0.5 * k * np.array([0.0, -0.8]), atol=1e-15)
    # the reach bounds the offset from the hip's touchdown place
    p4 = raibert_foothold(hip, v + [0, 3.0], v, T, h, max_offset=0.15)
    assert np.linalg.norm(p4[:2] - hip[:2]) == pytest.approx(0.15)
    with pytest.raises(ValueError):
        raibert_foothold(hip, v, v, T, 0.0)
