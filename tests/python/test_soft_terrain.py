"""Soft terrain (STANCE): compliant stance contacts and the online stiffness estimator, HyQ in
MuJoCo on a compliant floor built with the soft-ground design rule.

Everything asserted on the robot's behaviour is measured on the simulator (MuJoCo's CoM, base
pose, foot sites, contact forces and the contact rows' actual stiffness), not on the
controller's own output. About 25 s in total.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")
wbid = pytest.importorskip("wbid._wbid")

from wbid.robots import reference_configuration  # noqa: E402
from wbid.soft import ContactModel, EstimatorParams, FootStiffnessEstimator, SoftWalkController  # noqa: E402
from wbid.soft.experiments import Disturbance, Terrain, run_estimation, run_soft_walk, run_stand  # noqa: E402
from wbid.soft.options import add_soft_arguments, contact_model_from_args, make_terrain  # noqa: E402

K, D = 1e4, 200.0  # terrain per foot: N/m, N s/m
FEET = ("lh_foot", "lf_foot", "rh_foot", "rf_foot")


def test_rls_recovers_stiffness_damping_and_surface_from_synthetic_samples():
    rng = np.random.default_rng(0)
    est = FootStiffnessEstimator(EstimatorParams(forgetting=1.0))
    h = 0.0221  # ground height + foot radius
    for k in range(2000):
        t = 1e-3 * k
        z = h - 0.02 - 0.008 * np.sin(2 * np.pi * t) - 0.002 * np.sin(7 * t)
        zd = -0.008 * 2 * np.pi * np.cos(2 * np.pi * t) - 0.014 * np.cos(7 * t)
        f = K * (h - z) + D * (-zd) + rng.normal(0, 0.5)
        est.update(f, z, zd)
    assert est.stiffness == pytest.approx(K, rel=0.01)
    assert est.damping == pytest.approx(D, rel=0.05)
    assert est.surface_height == pytest.approx(h, abs=2e-4)
    assert est.ready


def test_soft_walk_controller_builds_compliant_contacts_and_keeps_force_on_stiffness_change():
    wc = SoftWalkController("hyq", contact_model=ContactModel("compliant", K, D))
    assert all(isinstance(wc.contacts[f], wbid.CompliantContact) for f in wc.feet)
    assert all(wc.contacts[f].horizon == 0.02 for f in wc.feet)  # the default preview horizon
    assert wc.position_task == "com"  # "auto": the CoM task from a 10 ms horizon on
    for T, task in ((None, "trunk"), (5e-3, "trunk"), (0.01, "com")):
        one = SoftWalkController("hyq", contact_model=ContactModel("compliant", K, D, horizon=T))
        assert one.position_task == task and one.contacts["lf_foot"].horizon == (T or 1e-3)
    with pytest.raises(ValueError):
        ContactModel("compliant", K, D, horizon=0.0)
    q = reference_configuration(wc.config)
    wc.start(q, np.zeros(wc.robot.nv))
    c = wc.contacts["lf_foot"]
    c.set_penetration(0.02, 0.01)
    f0 = c.model_force(c.penetration, c.penetration_rate)
    wc.set_foot_stiffness("lf_foot", 2 * K, D)
    assert c.stiffness == 2 * K
    assert c.model_force(c.penetration, c.penetration_rate) == pytest.approx(f0, rel=1e-9)
    rigid = SoftWalkController("hyq")
    assert all(isinstance(rigid.contacts[f], wbid.PointContact) for f in rigid.feet)


@pytest.fixture(scope="module")
def estimation():
    """HyQ standing with the front feet on a soft patch (K, D) and the hind feet on MuJoCo's
    rigid default floor, CoM swaying ±3 cm fore-aft at 1 Hz; the controller starts from the
    estimator's rigid-like prior and receives the converged estimates."""
    return run_estimation(Terrain.front_soft(K, D), duration=3.0,
                          disturbance=Disturbance("sway", 0.03, (1.0, 0.0, 0.0), 1.0))


def test_estimator_converges_within_20_percent_on_each_foot(estimation):
    run, est = estimation
    truth = run.logs["truth"]  # MuJoCo's K_eq = K I / R of each foot's normal row
    assert truth["lf_foot"][0] == pytest.approx(K, rel=0.02)  # the design rule holds
    assert truth["lh_foot"][0] > 5 * K  # hind feet on the rigid floor
    for f in FEET:
        assert est[f].stiffness == pytest.approx(truth[f][0], rel=0.2), f
    for f in ("lf_foot", "rf_foot"):  # soft feet: fast and tight, damping too
        assert est[f].ready
        assert est[f].damping == pytest.approx(truth[f][1], rel=0.2)
        k_log = run.logs["k_est"][:, FEET.index(f)]
        assert abs(k_log[1000] / truth[f][0] - 1) < 0.2  # within 20 % after 1 s
    # the estimates reached the controller's compliant contacts and it stood fine
    assert run.logs["stiffness"][-1, FEET.index("lf_foot")] == pytest.approx(est["lf_foot"].stiffness, rel=0.05)
    assert run.metrics["qp_failures"] == 0 and not run.metrics["fell"]
    assert run.metrics["com_err_rms"] < 3e-3


def _stand_metrics(dist, models, duration=3.0):
    """run_stand metrics on K = 10 kN/m ground of each contact model (label → model)."""
    return {k: run_stand(cm, Terrain.soft(K, D), dist, duration=duration, stop_on_fall=False).metrics
            for k, cm in models.items()}


@pytest.fixture(scope="module")
def aggressive_sway():
    """Lateral CoM sway ±2 cm at 3 Hz (7 m/s² peak) on K = 10 kN/m ground: rigid contacts, the
    one-tick compliant model (trunk task) and the default 20 ms horizon (CoM task)."""
    return _stand_metrics(Disturbance("sway", 0.02, (0.0, 1.0, 0.0), 3.0), {
        "rigid": ContactModel("rigid"),
        "one tick": ContactModel("compliant", K, D, sync="blend", horizon=None),
        "horizon": ContactModel("compliant", K, D, sync="blend")})


@pytest.mark.parametrize("variant", ["one tick", "horizon"])
def test_compliant_controller_beats_rigid_on_soft_ground_under_aggressive_sway(aggressive_sway,
                                                                               variant):
    rigid, comp = aggressive_sway["rigid"], aggressive_sway[variant]
    print("\nrigid", rigid, f"\ncompliant {variant}", comp)
    # The rigid controller's QP fails (its relaxed problem then keeps the robot up, rolling
    # and sliding); the compliant one's never does.
    assert rigid["qp_failures"] > 0 and (rigid["fell"] or rigid["roll_std"] > 10 * comp["roll_std"])
    assert not comp["fell"] and comp["qp_failures"] == 0
    assert comp["com_err_rms"] < 0.5 * rigid["com_err_rms"]
    assert comp["base_z_ptp"] < 0.5 * rigid["base_z_ptp"]
    assert comp["roll_ptp"] < 0.5 * rigid["roll_ptp"] and comp["pitch_ptp"] < 0.5 * rigid["pitch_ptp"]
    if variant == "one tick":
        # the QP's normal forces are the ones the terrain delivers (rigid: they are not); with a
        # horizon they are the ones planned for t + T, which the terrain delivers only later
        assert comp["force_err_rms"] < 0.2 * rigid["force_err_rms"]


def test_horizon_controller_beats_rigid_under_fast_vertical_sway():
    """CoM sway ±2 cm vertically at 3 Hz: the load on every foot changes by ±7 m/s² · m, which
    on 10 kN/m ground needs the feet to travel; both stand, the compliant controller (20 ms
    horizon, CoM task) tracks with a smaller CoM error."""
    m = _stand_metrics(Disturbance("sway", 0.02, (0.0, 0.0, 1.0), 3.0),
                       {"rigid": ContactModel("rigid"), "compliant": ContactModel("compliant", K, D)})
    print("\n", m)
    assert all(not r["fell"] and r["qp_failures"] == 0 for r in m.values())
    assert m["compliant"]["com_err_rms"] < 0.75 * m["rigid"]["com_err_rms"]


def test_compliant_controller_tracks_a_mild_sway_like_the_rigid_one():
    """The other side of the comparison: with a mild disturbance the rigid controller is already
    sub-millimetre on soft ground (light legs, ideal torques); the compliant one is as good
    within 1 mm, and its propagated penetration follows the simulator's."""
    terrain = Terrain.soft(K, D)
    dist = Disturbance("sway", 0.03, (0.0, 1.0, 0.0), 1.0)
    rigid = run_stand(ContactModel("rigid"), terrain, dist, duration=2.5).metrics
    comp = run_stand(ContactModel("compliant", K, D, sync="blend"), terrain, dist, duration=2.5).metrics
    assert rigid["com_err_rms"] < 1e-3 and rigid["qp_failures"] == 0
    assert comp["com_err_rms"] < rigid["com_err_rms"] + 1e-3 and comp["qp_failures"] == 0
    assert comp["pen_model_err_rms"] < 5e-4
    assert comp["base_z_ptp"] < 1e-3 and comp["roll_ptp"] < 0.1


def test_compliant_crawl_on_soft_ground():
    """0.15 m crawl (one gait cycle, every foot steps; CI time); the walk's load / unload ramps
    bound the force planned for t + T: the bound set at each tick of a ramp is the planner's load
    T = 20 ms later."""
    bounds = []  # (tick, foot index, bound set by set_reference / f_nominal)

    def record(tick, wc, sol):
        for j, f in enumerate(FEET):
            if f in wc._fmax_target:
                bounds.append((tick, j, wc._fmax_target[f] / wc.f_nominal))

    r = run_soft_walk(ContactModel("compliant", K, D), Terrain.soft(K, D), distance=0.15, callback=record)
    s = r.summary
    assert not s["fell"] and s["qp_failures"] == 0
    assert s["distance"] >= 0.14
    assert s["com_err_3d_rms"] < 1e-3  # rigid controller: 0.28 mm
    assert s["foot_slip_max"] < 0.01  # foot site, includes the sphere's rolling (rigid: 6.8 mm)
    load = r.logs["load"]  # the planner's load factors, one row per tick
    checked = 0
    for tick, j, bound in bounds:
        ahead = tick + 20
        in_ramp = 0.0 < load[tick, j] < 1.0
        if in_ramp and ahead < len(load) and 0.0 < load[ahead, j] < 1.0:  # same ramp 20 ms later
            assert bound == pytest.approx(load[ahead, j], abs=0.02), (tick, FEET[j])
            checked += 1
    assert checked > 100


def test_compliant_crawl_on_softer_ground_sways_less_than_rigid():
    """5 kN/m: with the posture task off the compliant stance legs (the default) the compliant
    controller crawls like the rigid one and its base rolls less (over 0.3 m: 0.34 vs 0.32 mm CoM RMS,
    roll 0.055 vs 0.090° p-p); with the posture task kept there (0.92 mm, 773 ticks of lost
    stance contact) the apex foot of a three-foot stance unloads. The test crawls 0.15 m (CI time)."""
    K5, D5 = 5e3, 100.0
    runs = {label: run_soft_walk(cm, Terrain.soft(K5, D5), distance=0.15).summary
            for label, cm in (("rigid", ContactModel("rigid")),
                              ("compliant", ContactModel("compliant", K5, D5)))}
    rigid, comp = runs["rigid"], runs["compliant"]
    assert not comp["fell"] and comp["qp_failures"] == 0 and comp["stance_contact_lost_ticks"] == 0
    assert comp["com_err_3d_rms"] < 0.5e-3
    assert comp["com_err_3d_rms"] < rigid["com_err_3d_rms"] + 0.1e-3
    assert comp["base_roll_ptp"] < 0.8 * rigid["base_roll_ptp"]
    assert comp["base_pitch_ptp"] < rigid["base_pitch_ptp"] * 1.05
    assert comp["foot_slip_max"] < rigid["foot_slip_max"]


def test_load_task_loads_a_touched_down_compliant_foot_to_its_share():
    """With the load task a touched-down foot carries its share (in MuJoCo) when its load ramp
    ends (without it, whatever the penetration reached: 50-160 N with the stance posture task),
    and the swing error falls."""
    cm = ContactModel("compliant", K, D, load_task_weight=1e-3)
    mass = []
    r = run_soft_walk(cm, Terrain.soft(K, D), distance=0.15,
                      callback=lambda tick, wc, sol: mass.append(wc.mass) if not mass else None)
    assert not r.summary["fell"] and r.summary["qp_failures"] == 0
    assert r.summary["swing_err_max"] < 0.006  # 10.6 mm without the task (0.5 m), rigid 10.3 mm
    share = mass[0] * 9.81 / 4
    load, fz = r.logs["load"], r.logs["forces"][:, :, 2]
    ends = [(i, j) for j in range(4) for i in range(1, len(load))
            if load[i, j] >= 1.0 and 0.0 < load[i - 1, j] < 1.0]  # a load ramp ends
    assert len(ends) >= 4
    for i, j in ends:
        assert fz[i, j] == pytest.approx(share, rel=0.1), (r.logs["t"][i], FEET[j])


def test_cli_options():
    import argparse

    p = add_soft_arguments(argparse.ArgumentParser())
    a = p.parse_args(["--terrain", "soft", "--contact-model", "compliant", "--stiffness", "2e4",
                      "--damping", "300"])
    cm = contact_model_from_args(a)
    assert cm.compliant and cm.stiffness == 2e4 and cm.damping == 300 and cm.horizon == 0.02
    one_tick = p.parse_args(["--contact-model", "compliant", "--contact-horizon", "0"])
    assert contact_model_from_args(one_tick).horizon is None
    t = make_terrain(a)
    assert t.ground.stiffness == 2e4 and t.ground.damping == 300
    d = p.parse_args([])
    assert not contact_model_from_args(d).compliant and make_terrain(d).ground is None
