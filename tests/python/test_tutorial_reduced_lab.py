"""Tutorial chapters 7 (the reduced problem), 8 (soft ground) and 10 (the lab): each script runs as
a user runs it, with --quick, in a subprocess, and what it prints is checked against references
that do not come from wbid: the lecture's counts of the QP sizes, Pinocchio (RNEA, the
gravity torques, Jacobians and the CoM of the simulated states), closed forms (a floor's static
sinking m g / (4 K), Newton's law m Δċ = ∫ (Σ f + m g) dt, Coulomb's law) applied to the
simulator's own contact forces."""

import numpy as np
import pinocchio as pin

from script_output import run_script
from wbid_helpers import pin_model

LWA = pin.LOCAL_WORLD_ALIGNED
HYQ_FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
TALOS_SOLES = ["left_sole_link", "right_sole_link"]


def run_chapter(name: str) -> dict:
    return run_script(f"examples/tutorial/{name}", "--quick")


def _rnea_residual(model, q, v, qdd, tau, wrenches):
    """RNEA(q, v, q̈) − (Sᵀτ + Σ J_frameᵀ w), forces / wrenches in world axes at the frames."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    rhs = np.zeros(model.nv)
    rhs[6:] = tau
    for frame, w in wrenches.items():
        rhs += pin.getFrameJacobian(model, data, model.getFrameId(frame), LWA)[:len(w)].T @ w
    lhs = pin.rnea(model, data, q, v, qdd)
    return lhs - rhs, np.abs(lhs).max()


# ------------------------------------------------------------------------------------------------
# Chapter 7: the same answer from the 6 base rows


def test_07_reduced_same_answer_and_the_lecture_sizes():
    out = run_chapter("07_reduced.py")
    variants = ("full", "reduced", "eliminated", "default")
    # robot -> (contacts, force variables k, motion rows m, inequality rows of the contacts)
    cases = {
        "hyq": (HYQ_FEET, 4 * 3, 4 * 3, 4 * (4 + 1)),                  # 4 points: a 4-facet pyramid + the f_n bound row
        "talos": (TALOS_SOLES, 2 * 4 * 3, 2 * 6, 2 * (4 * 4 + 1)),     # 2 soles of 4 corners, 6D motion rows
    }
    for robot, (contacts, k, m, cone_rows) in cases.items():
        model = pin_model(robot)
        nv, na = model.nv, model.nv - 6
        assert out[f"{robot}_nv"] == nv and out[f"{robot}_na"] == na
        assert out[f"{robot}_contacts"].sum() == k
        # The lecture's counts: variables n+6 + n + k (full) and n+6 + k (reduced), equalities
        # n+6 + rows (full) and 6 + rows (reduced); the elimination leaves the free variables only.
        expected = {
            "full": [nv + na + k, nv + m, cone_rows + na],
            "reduced": [nv + k, 6 + m, cone_rows + na],
            "eliminated": [nv + k - 6 - m, 0, cone_rows + na],
            "default": [nv + k - 6 - m, 0, cone_rows],     # the torque limits screened out (slack)
        }
        for name in variants:
            assert list(out[f"{robot}_{name}_qp"]) == expected[name], (robot, name)

        q, v = out[f"{robot}_q"], out[f"{robot}_v"]
        full = {key: out[f"{robot}_full_{key}"] for key in ("qdd", "tau")}
        for name in variants:
            qdd, tau = out[f"{robot}_{name}_qdd"], out[f"{robot}_{name}_tau"]
            wrenches = {c: out[f"{robot}_{name}_force_{c}"] for c in contacts}
            # every formulation's torques satisfy the whole dynamics, base rows included (Pinocchio)
            res, scale = _rnea_residual(model, q, v, qdd, tau, wrenches)
            assert np.abs(res).max() <= 1e-9 * (1 + scale), (robot, name, np.abs(res).max())
            # and they are the same answer
            for key, value in (("qdd", qdd), ("tau", tau)):
                ref = full[key]
                assert np.abs(value - ref).max() <= 1e-8 * (1 + np.abs(ref).max()), (robot, name, key)
            for c in contacts:
                ref = out[f"{robot}_full_force_{c}"]
                assert np.abs(wrenches[c] - ref).max() <= 1e-8 * (1 + np.abs(ref).max()), (robot, name, c)
            assert np.all(out[f"{robot}_{name}_diff_rel"] <= 1e-8), (robot, name)
            assert np.all(out[f"{robot}_{name}_newton_euler"] <= 1e-9), (robot, name)
        # Σ f = m (c̈ − g) at the final state (Newton, Pinocchio's CoM acceleration)
        data = model.createData()
        pin.centerOfMass(model, data, q, v, full["qdd"])
        total = sum(out[f"{robot}_full_force_{c}"][:3] for c in contacts)
        mass = pin.computeTotalMass(model)
        np.testing.assert_allclose(total, mass * (data.acom[0] - model.gravity.linear), atol=1e-6 * mass)
        # the point of the reduction: the eliminated QP is faster to solve than the full one
        assert out[f"{robot}_eliminated_step_us"] < out[f"{robot}_full_step_us"], robot
    assert len(out["load"]) == 3


# ------------------------------------------------------------------------------------------------
# Chapter 8: compliant contacts on soft ground


def test_08_soft_ground_against_the_floor_law_and_newton():
    out = run_chapter("08_soft_ground.py")
    model = pin_model("hyq")
    data = model.createData()
    mass = pin.computeTotalMass(model)
    g = -model.gravity.linear[2]
    K, D = out["K"], out["D"]
    assert abs(out["mass"] - mass) < 1e-9 * mass
    for foot in HYQ_FEET:                        # MuJoCo's floor is the spring-damper designed
        k_eq, b_eq = out[f"K_eq_{foot}"]
        assert abs(k_eq / K - 1) < 0.01 and abs(b_eq / D - 1) < 0.01, foot
    # at rest the four springs carry the weight: Σ K ε = m g
    assert abs(out["pen_start_mean"] - mass * g / (4 * K)) < 0.01 * mass * g / (4 * K)
    assert abs(out["pen_start"].mean() - out["pen_start_mean"]) < 1e-12
    controllers = ("rigid", "one_tick", "horizon")
    for c in controllers:
        p = f"sway_z_{c}"
        assert out[f"{p}_fell"] == 0 and out[f"{p}_qp_failures"] == 0, c
        # Newton over whole periods of the sway (the CoM back where it was, at the same speed):
        # the mean of MuJoCo's normal forces is the weight
        t0, t1 = out[f"{p}_window"]
        assert abs(round(3.0 * (t1 - t0)) - 3.0 * (t1 - t0)) < 1e-9      # whole 3 Hz periods
        assert abs(out[f"{p}_force_sim_mean"] - mass * g) < 1e-3 * mass * g, c
        # the CoM the errors are measured on is the robot's (Pinocchio, at MuJoCo's final state)
        c_pin = pin.centerOfMass(model, data, out[f"{p}_final_q"])
        assert np.abs(c_pin - out[f"{p}_final_com"]).max() < 1e-9, c
        # the feet sink by ≈ the load swing / K: ±0.7 m g / 4 / K above the static 21 mm
        assert 0.03 < out[f"{p}_pen_max"] < 0.05, c
    # The findings of the chapter, measured on the simulator:
    # the 20 ms horizon tracks the CoM better than the rigid model, the one-tick law worse,
    e = {c: out[f"sway_z_{c}_com_err_rms"] for c in controllers}
    assert e["horizon"] < e["rigid"] < e["one_tick"], e
    # the QP's normal forces are closest to MuJoCo's with the one-tick law, furthest when rigid,
    f = {c: out[f"sway_z_{c}_force_err_rms"] for c in controllers}
    assert f["one_tick"] < f["horizon"] < f["rigid"], f
    # and the one-tick law's propagated penetration follows MuJoCo's more closely
    assert out["sway_z_one_tick_pen_model_err_rms"] < out["sway_z_horizon_pen_model_err_rms"]


# ------------------------------------------------------------------------------------------------
# Chapter 10: the lab


def _check_quasi_static_mapping(out, model):
    """The quasi-static controller's last tick, redone with Pinocchio: G f = w with the smallest f,
    and τ = g_j(q) − J_cjᵀ f + D q̇_j."""
    q, v, w, f, tau = (out[f"qs_check_{k}"] for k in ("q", "v", "wrench", "f", "tau"))
    data = model.createData()
    c = pin.centerOfMass(model, data, q).copy()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    G, J = [], []
    for foot in HYQ_FEET:
        fid = model.getFrameId(foot)
        p = data.oMf[fid].translation - c
        G.append(np.vstack([np.eye(3), pin.skew(p)]))
        J.append(pin.getFrameJacobian(model, data, fid, LWA)[:3])
    G, J = np.hstack(G), np.vstack(J)
    np.testing.assert_allclose(G @ f, w, atol=1e-8 * np.abs(w).max())          # the wrench is made
    np.testing.assert_allclose(f, G.T @ np.linalg.solve(G @ G.T, w), atol=1e-8 * np.abs(f).max())  # min ‖f‖
    gravity = pin.computeGeneralizedGravity(model, data, q)
    expected = gravity[6:] - J[:, 6:].T @ f + model.damping[6:] * v[6:]
    np.testing.assert_allclose(tau, expected, atol=1e-8 * np.abs(expected).max())


def test_10_lab_three_controllers_on_the_simulator():
    out = run_chapter("10_lab.py")
    model = pin_model("hyq")
    data = model.createData()
    mass = pin.computeTotalMass(model)
    weight = -mass * model.gravity.linear
    mu = out["floor_mu"]
    assert out["control_period"] == 0.004 and abs(out["mass"] - mass) < 1e-9 * mass
    _check_quasi_static_mapping(out, model)
    hz = [f"{x:g}hz" for x in out["frequencies"]]
    durations = dict(zip(hz, out["phase_durations"]))
    for key in ("qs", "qp", "cones"):
        reached = [h for h in hz if f"{key}_{h}_complete" in out]
        assert reached[:2] == hz[:2], key        # everybody completes the slow sways
        for h in reached:
            p = f"{key}_{h}"
            # Coulomb: MuJoCo's floor never pulls and never gives more than μ f_n
            assert out[f"{p}_fn_sim_min"] >= -1e-9 and out[f"{p}_ratio_sim_max"] <= mu + 1e-6, p
            # Newton over the phase: m Δċ = T (mean Σ f − m g), with MuJoCo's forces and CoM velocity
            # (on the phases without a slip: once sliding and tumbling, the one-tick discretisation
            # of the momentum, J_com(q_k) v_k+1 − J_com(q_k−1) v_k, is off by a few N s)
            if out[f"{p}_complete"] and out[f"{p}_slip_t"] < 0:
                mean = out[f"{p}_force_sim_mean"]
                rate = mass * out[f"{p}_com_vel_change"] / durations[h]
                np.testing.assert_allclose(mean - weight, rate, atol=0.05, err_msg=p)
        # the CoM the errors are measured on is the robot's (Pinocchio, at MuJoCo's final state)
        c_pin = pin.centerOfMass(model, data, out[f"{key}_final_q"])
        assert np.abs(c_pin - out[f"{key}_final_com"]).max() < 1e-9, key
    # What each gets right: the slow sways, no slip, sub-millimetre CoM tracking.
    for key in ("qs", "qp", "cones"):
        for h in hz[:2]:
            p = f"{key}_{h}"
            assert out[f"{p}_slip_t"] < 0 and out[f"{p}_slide_max"] < 0.005, p
            assert out[f"{p}_com_err_rms"] < 1e-3 and out[f"{p}_fn_cmd_min"] > 0, p
    # The quasi-static one gets the trunk's roll wrong (no model of the legs' motion): ≥ 5x the QP's.
    for h in hz[:2]:
        assert out[f"qs_{h}_roll_ptp"] > 5 * out[f"qp_{h}_roll_ptp"], h
    # At 1.5 Hz the least-squares distribution (pseudo-inverse, or the QP's force regularisation
    # without cones) asks the unloaded feet for more friction than the floor has: they slide, and
    # the robot falls; the quasi-static controller then even asks the floor to pull (f_n < 0).
    for key in ("qs", "qp"):
        p = f"{key}_{hz[2]}"
        assert out[f"{p}_slip_t"] >= 0 and out[f"{p}_ratio_cmd_at_slip"] > mu, p
        assert out[f"{p}_slide_max"] > 0.05 and out[f"{key}_fell"] == 1, p
    assert min(out[f"qs_{h}_fn_cmd_min"] for h in hz if f"qs_{h}_fn_cmd_min" in out) < 0
    for h in hz:                                 # wbid's pyramids keep f_n ≥ 0, cones or not
        if f"qp_{h}_fn_cmd_min" in out:
            assert out[f"qp_{h}_fn_cmd_min"] > -1e-6, h
    # The cones: the whole run without a slip, every commanded force inside the floor's cone;
    # at 2 Hz (more than the floor can give) it trades the CoM tracking for it.
    assert out["cones_fell"] == 0
    for h in hz:
        p = f"cones_{h}"
        assert out[f"{p}_slip_t"] < 0 and out[f"{p}_slide_max"] < 0.005, p
        assert out[f"{p}_fn_cmd_min"] > -1e-6 and out[f"{p}_ratio_cmd_max"] <= mu + 1e-9, p
        assert out[f"{p}_tau_cmd_ratio_max"] <= 1.0 + 1e-9, p
    assert out[f"cones_{hz[3]}_com_err_max"] > 10 * out[f"cones_{hz[1]}_com_err_max"]
