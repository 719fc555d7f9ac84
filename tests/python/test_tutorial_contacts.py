"""The tutorial's chapters 4–6 (examples/tutorial/04_floating_base.py, 05_contacts.py,
06_force_vs_acceleration.py) run as a reader runs them, with --quick, in a subprocess; what they
print is checked against references computed here, never against stored numbers:

- Pinocchio built from the same URDF: forward dynamics and the CoM's acceleration for random
  torques (no contact: c̈ = g), RNEA(q, v, q̈) = Sᵀτ + J_cᵀ f at the printed states, Newton
  (Σf = m (c̈ − g)) and Euler (Σ (p − c) × f = L̇, the centroidal momentum's rate), the feet's
  accelerations, and each force weighting's distribution as the minimiser of its cost
  (fᵀ W f or ‖τ‖²) under the base rows, solved here from its KKT system;
- closed forms: the free fall of the integrator, the friction pyramid's facets, the least
  friction a slope needs, the CoM's sag Δm g / (m Kp) under an unknown payload;
- MuJoCo's contact forces (Newton for the simulated robot at rest with its payload).
"""

import functools

import numpy as np
import pinocchio as pin

from script_output import run_script
from wbid.loading import MODELS, robots_dir
from wbid_helpers import pin_model

LWA = pin.LOCAL_WORLD_ALIGNED
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]


@functools.lru_cache(maxsize=None)
def run_chapter(name: str) -> dict:
    return run_script(f"examples/tutorial/{name}", "--quick", timeout=180)


@functools.lru_cache(maxsize=None)
def model(name: str):
    m = pin_model(name)
    pin.loadReferenceConfigurations(m, str(robots_dir() / MODELS[name][1]), False)
    return m


def com_acceleration(m, q, v, a):
    data = m.createData()
    pin.centerOfMass(m, data, q, v, a)
    return data.com[0].copy(), data.acom[0].copy()


def contact_jacobians(m, data, q, feet=FEET):
    """3 x nv translational Jacobians of the feet (world axes at the feet), stacked."""
    pin.computeJointJacobians(m, data, q)
    pin.framesForwardKinematics(m, data, q)
    return np.vstack([pin.getFrameJacobian(m, data, m.getFrameId(f), LWA)[:3] for f in feet])


def foot_positions(m, q, feet=FEET):
    data = m.createData()
    pin.framesForwardKinematics(m, data, q)
    return {f: data.oMf[m.getFrameId(f)].translation.copy() for f in feet}


def check_dynamics(m, q, v, qdd, tau, forces):
    """RNEA(q, v, q̈) = Sᵀτ + J_cᵀ f; returns J_c and the RNEA vector."""
    data = m.createData()
    Jc = contact_jacobians(m, data, q)
    rhs = np.concatenate([np.zeros(6), tau]) + Jc.T @ forces
    lhs = pin.rnea(m, m.createData(), q, v, qdd)
    np.testing.assert_allclose(lhs, rhs, atol=1e-7 * (1.0 + np.abs(lhs).max()))
    return Jc, lhs


def check_newton_euler(m, q, v, qdd, forces):
    """Σf = m (c̈ − g) and Σ (p_i − c) × f_i = L̇ about the CoM, all from Pinocchio."""
    mass = pin.computeTotalMass(m)
    c, acom = com_acceleration(m, q, v, qdd)
    f = forces.reshape(-1, 3)
    np.testing.assert_allclose(f.sum(axis=0), mass * (acom - m.gravity.linear), atol=1e-7 * mass * 9.81)
    data = m.createData()
    dh = pin.computeCentroidalMomentumTimeVariation(m, data, q, v, qdd)
    feet = foot_positions(m, q)
    moment = sum(np.cross(feet[name] - c, fi) for name, fi in zip(FEET, f))
    np.testing.assert_allclose(moment, dh.angular, atol=1e-7 * mass * 9.81)
    return moment


def feet_forces(out, prefix):
    return np.concatenate([out[f"{prefix}{foot}"] for foot in FEET])


# ----------------------------------------------------------------------------- chapter 4


def test_floating_base_no_torque_moves_the_com():
    out = run_chapter("04_floating_base.py")
    for name, nv in (("hyq", 18), ("talos", 38)):
        m = model(name)
        assert out[f"{name}_nv"] == m.nv == nv and out[f"{name}_na"] == m.nv - 6
        q, v, tau = out[f"{name}_sample_q"], out[f"{name}_sample_v"], out[f"{name}_sample_tau"]
        assert np.abs(tau).max() > 1.0 and np.any(v != 0)          # a real push, legs moving
        a = pin.aba(m, m.createData(), q, v, np.concatenate([np.zeros(6), tau]))
        _, acom = com_acceleration(m, q, v, a)
        np.testing.assert_allclose(acom, m.gravity.linear, atol=1e-9)          # Newton, no contact
        np.testing.assert_allclose(out[f"{name}_sample_com_acc"], acom, atol=1e-9)
        assert out[f"{name}_com_acc_dev_max"] < 1e-9


def test_floating_base_rows_with_joints_held_are_a_free_fall():
    out = run_chapter("04_floating_base.py")
    m = model("hyq")
    q = m.referenceConfigurations["standing"].copy()
    data = m.createData()
    M = pin.crba(m, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(m, data, q, np.zeros(m.nv))
    base = np.linalg.solve(M[:6, :6], -h[:6])
    R = pin.Quaternion(q[3:7]).matrix()
    np.testing.assert_allclose(base, np.concatenate([R.T @ m.gravity.linear, np.zeros(3)]), atol=1e-9)
    np.testing.assert_allclose(out["hyq_qdd_base_joints_held"], base, atol=1e-9)


def test_floating_base_controller_without_contacts_falls():
    out = run_chapter("04_floating_base.py")
    m = model("hyq")
    assert out["no_contact_qp_ok"] == 1.0
    q, v, qdd, tau = (out[f"no_contact_{k}"] for k in ("q", "v", "qdd", "tau"))
    check_dynamics(m, q, v, qdd, tau, np.zeros(12))           # M q̈ + h = Sᵀτ, base rows = 0
    _, acom = com_acceleration(m, q, v, qdd)
    np.testing.assert_allclose(acom, m.gravity.linear, atol=1e-8)
    np.testing.assert_allclose(out["no_contact_com_acc"], acom, atol=1e-8)
    T, dt, g = out["no_contact_time"], 1e-3, 9.81
    assert abs(out["free_fall_drop"] - 0.5 * g * T * (T + dt)) < 1e-12
    assert abs(out["no_contact_com_drop"] - 0.5 * g * T * (T + dt)) < 1e-6 * out["free_fall_drop"]
    q0 = m.referenceConfigurations["standing"]
    drop = pin.centerOfMass(m, m.createData(), q0)[2] - pin.centerOfMass(m, m.createData(), q)[2]
    assert abs(drop - out["no_contact_com_drop"]) < 1e-9


def test_floating_base_with_contact_forces_stands_and_sways():
    out = run_chapter("04_floating_base.py")
    m = model("hyq")
    q, v, qdd, tau = out["q"], out["v"], out["qdd"], out["tau"]
    f = feet_forces(out, "f_")
    check_dynamics(m, q, v, qdd, tau, f)
    moment = check_newton_euler(m, q, v, qdd, f)
    assert np.linalg.norm(moment) > 0.01          # a moving state: Euler's rows are not trivial
    np.testing.assert_allclose(out["contact_sum_f"], f.reshape(-1, 3).sum(axis=0), atol=1e-9)
    assert abs(out["m_g"] - pin.computeTotalMass(m) * 9.81) < 1e-9
    _, acom = com_acceleration(m, q, v, qdd)
    assert np.abs(acom).max() > 0.1               # the CoM accelerates: Σf ≠ m g
    assert out["contact_com_error_max"] < 1e-3
    assert out["contact_newton_residual_max"] < 1e-8 and out["contact_euler_residual_max"] < 1e-8
    for fi in f.reshape(-1, 3):
        assert fi[2] > 0 and np.hypot(fi[0], fi[1]) <= 0.7 * fi[2]


# ----------------------------------------------------------------------------- chapter 5


def pyramid(n, mu, facets=4):
    """The inner pyramid's rows (rows · f <= 0), tangents as wbid's tangent_basis."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = a - a.dot(n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    mu_eff = mu * np.cos(np.pi / facets)
    th = 2 * np.pi * np.arange(facets) / facets
    return np.array([np.cos(t) * t1 + np.sin(t) * t2 - mu_eff * n for t in th]), t1, t2


def kkt_forces(m, q, v, qdd, kind, W=None):
    """The force distribution each weighting should give at (q, v, q̈): the minimiser of its cost
    subject to the 6 base rows J_bᵀ f = (M q̈ + h)_base (the cones slack)."""
    Jc = contact_jacobians(m, m.createData(), q)
    rnea = pin.rnea(m, m.createData(), q, v, qdd)
    A, b = Jc[:, :6].T, rnea[:6]
    if kind == "min_torque":               # τ = rnea_j − J_jᵀ f: ‖τ‖² = ‖a − B f‖²
        B, a = Jc[:, 6:].T, rnea[6:]
        H, g = B.T @ B, -B.T @ a
    else:
        H = np.eye(12) if W is None else np.kron(np.eye(4), W)
        g = np.zeros(12)
    K = np.block([[H, A.T], [A, np.zeros((6, 6))]])
    return np.linalg.solve(K, np.concatenate([-g, b]))[:12]


def test_contacts_rigid_feet_and_dynamics():
    out = run_chapter("05_contacts.py")
    m = model("hyq")
    q, v = out["q"], out["v"]
    feet0, feet = foot_positions(m, out["q0"]), foot_positions(m, q)
    assert max(np.linalg.norm(feet[f] - feet0[f]) for f in FEET) < 1e-5     # the feet stay
    for w in ("identity", "custom", "min_torque"):
        qdd, tau, f = out[f"{w}_qdd"], out[f"{w}_tau"], feet_forces(out, f"{w}_f_")
        check_dynamics(m, q, v, qdd, tau, f)
        check_newton_euler(m, q, v, qdd, f)
        data = m.createData()
        pin.forwardKinematics(m, data, q, v, qdd)
        pin.updateFramePlacements(m, data)
        for foot in FEET:           # J_c q̈ + J̇_c q̇ = 0: the feet's classical acceleration
            acc = pin.getFrameClassicalAcceleration(m, data, m.getFrameId(foot), LWA).linear
            assert np.linalg.norm(acc) < 1e-8
        assert np.all(np.abs(tau) < m.effortLimit[6:])          # the torque limits are slack
        assert abs(out[f"{w}_tau_norm"] - np.linalg.norm(tau)) < 1e-9
    shift = out["com_shift"]
    assert abs(shift[1] - 0.04) < 1e-3 and out["com_error_max"] < 1e-3


def test_contacts_force_weightings_are_their_minimisers():
    out = run_chapter("05_contacts.py")
    m = model("hyq")
    q, v = out["q"], out["v"]
    W = out["custom_W"].reshape(3, 3)
    for w, kw in (("identity", {}), ("custom", {"W": W}), ("min_torque", {})):
        want = kkt_forces(m, q, v, out[f"{w}_qdd"], w, **kw)
        got = feet_forces(out, f"{w}_f_")
        np.testing.assert_allclose(got, want, atol=1e-6, err_msg=w)     # N, of ≈ 1000 N in all
    # and not each other's: the three distributions differ by tens of newtons
    ident, custom, mintau = (feet_forces(out, f"{w}_f_") for w in ("identity", "custom", "min_torque"))
    assert np.abs(ident - custom).max() > 5 and np.abs(ident - mintau).max() > 20
    # at the same state, the least ‖τ‖ is the min-torque weighting's, by a margin
    assert out["min_torque_tau_norm"] < 0.95 * min(out["identity_tau_norm"], out["custom_tau_norm"])
    assert out["min_torque_tau_norm_mean_run"] < min(out["identity_tau_norm_mean_run"],
                                                     out["custom_tau_norm_mean_run"])


def test_contacts_friction_on_the_slope():
    out = run_chapter("05_contacts.py")
    alpha = np.radians(out["slope_deg"])
    n = np.array([-np.sin(alpha), 0.0, np.cos(alpha)])
    np.testing.assert_allclose(out["slope_normal"], n, atol=1e-12)
    rows, t1, t2 = pyramid(n, out["mu"])
    least = None
    for w in ("identity", "custom", "min_torque"):
        f = feet_forces(out, f"{w}_f_").reshape(-1, 3)
        assert np.all(f @ rows.T <= 1e-9), w                      # inside every pyramid
        use = np.hypot(f @ t1, f @ t2) / (f @ n)
        assert abs(out[f"{w}_friction_use_max"] - use.max()) < 1e-9
        # No distribution uses less than the totals' ratio: Σ|f·t1| <= max(use) Σ f·n.
        total = f.sum(axis=0)
        least = abs(total @ t1) / (total @ n)
        assert use.max() >= least - 1e-12
    assert abs(least - np.tan(alpha)) < 0.02 * np.tan(alpha)          # ≈ tan α near rest
    assert abs(out["tan_slope"] - np.tan(alpha)) < 1e-12
    # the custom W (horizontal forces dearer) comes close to the least; the identity does not
    assert out["custom_friction_use_max"] < 1.15 * least < out["identity_friction_use_max"]


def test_contacts_custom_weighting_changes_nothing_on_flat_ground():
    out = run_chapter("05_contacts.py")
    m = model("hyq")
    q, v = out["flat_q"], np.zeros(m.nv)
    W = out["custom_W"].reshape(3, 3)
    # Pinocchio's minimisers of ‖f‖ and of Σ fᵀ W f on level feet, at the same q̈, agree.
    qdd = np.zeros(m.nv)
    np.testing.assert_allclose(kkt_forces(m, q, v, qdd, "custom", W=W), kkt_forces(m, q, v, qdd, "identity"),
                               atol=1e-9)
    assert out["flat_custom_minus_identity_max"] < 1e-3
    total = out["flat_identity_f"].reshape(-1, 3).sum(axis=0)
    assert abs(total[2] - pin.computeTotalMass(m) * 9.81) < 0.5      # at rest: Σf_z ≈ m g


def test_contacts_friction_pyramid_binds():
    out = run_chapter("05_contacts.py")
    mu = out["low_mu"]
    inner = mu * np.cos(np.pi / 4)
    assert abs(out["low_mu_inner"] - inner) < 1e-15
    assert out["low_mu_asked_acc_max"] > 3 * inner * 9.81           # the shift asks too much
    assert abs(out["low_mu_ratio_max"] - inner) < 1e-9                # and gets the pyramid's edge
    rows, _, _ = pyramid(np.array([0.0, 0.0, 1.0]), mu)
    f = feet_forces(out, "low_mu_f_").reshape(-1, 3)
    assert np.all(f @ rows.T <= 1e-9)
    np.testing.assert_allclose(np.abs(f[:, 1]), inner * f[:, 2], rtol=1e-9)   # every foot on a facet
    assert out["low_mu_friction_rows"] == 4 and out["low_mu_com_lag_max"] > 0.01


# ----------------------------------------------------------------------------- chapter 6


def test_force_vs_acceleration_same_state():
    out = run_chapter("06_force_vs_acceleration.py")
    m = model("hyq")
    mass = pin.computeTotalMass(m)
    assert abs(out["mass"] - mass) < 1e-9
    q, v = out["state_q"], np.zeros(m.nv)
    acc_ref = out["acc_ref"]
    for name in ("acc", "force", "force_w1"):
        qdd, tau, f = out[f"{name}_qdd"], out[f"{name}_tau"], out[f"{name}_f"]
        check_dynamics(m, q, v, qdd, tau, f)
        check_newton_euler(m, q, v, qdd, f)
        _, acom = com_acceleration(m, q, v, qdd)
        # c̈ near c̈_ref = (0, 2, 1) m/s²: within 10 % at weight 1 (the posture task takes its
        # share), within 1e-3 for the force task at w = 1, i.e. m² heavier
        tol = 1e-3 if name == "force_w1" else 0.1
        assert np.linalg.norm(acom - acc_ref) < tol * np.linalg.norm(acc_ref), name
        np.testing.assert_allclose(f.reshape(-1, 3).sum(axis=0), mass * (acom - m.gravity.linear), atol=1e-6)
    assert out["force_minus_acc_tau_max"] < 1e-6           # w_force = w_acc / m²: one problem
    assert out["force_w1_minus_acc_tau_max"] > 1e-3        # w = 1 on both: another


def test_force_vs_acceleration_same_motion_and_weight_units():
    out = run_chapter("06_force_vs_acceleration.py")
    m = model("hyq")
    ca = pin.centerOfMass(m, m.createData(), out["sway_acc_q"])
    cf = pin.centerOfMass(m, m.createData(), out["sway_force_q"])
    np.testing.assert_allclose(out["sway_acc_com"], ca, atol=1e-12)
    np.testing.assert_allclose(out["sway_force_com"], cf, atol=1e-12)
    np.testing.assert_allclose(ca, cf, atol=1e-9)
    np.testing.assert_allclose(out["sway_acc_q"], out["sway_force_q"], atol=1e-9)
    assert out["sway_com_difference_max"] < 1e-9
    assert out["sway_acc_error_max"] < 1e-3
    # against the stiff posture: CoMForceTask w = 1 is CoMTask w = m², and far from CoMTask w = 1
    assert abs(out["conflict_force_w1_error_max"] - out["conflict_acc_m2_error_max"]) < 1e-9
    assert out["conflict_acc_error_max"] > 50 * out["conflict_force_w1_error_max"]
    assert out["conflict_force_w1_posture_max"] > out["conflict_acc_posture_max"]


def test_force_vs_acceleration_payload_in_mujoco():
    out = run_chapter("06_force_vs_acceleration.py")
    m = model("hyq")
    mass = pin.computeTotalMass(m)
    assert abs(out["plant_mass"] - (mass + out["payload"])) < 1e-6
    sag = out["payload"] * 9.81 / (mass * 100.0)          # Kp = 100
    assert abs(out["sag_closed_form"] - sag) < 1e-12
    # the two tasks give the same torques, so the same sag, near the closed form
    assert abs(out["payload_acc_sag"] - out["payload_force_sag"]) < 1e-9
    assert 0.9 * sag < out["payload_acc_sag"] < 1.2 * sag
    # the force task told the true mass holds the height
    assert out["payload_mass_sag"] < 0.15 * sag
    for kind in ("acc", "force", "mass"):      # MuJoCo at rest carries the heavier robot
        assert abs(out[f"payload_{kind}_fz_sim"] - out["plant_mass"] * 9.81) < 5e-3 * out["plant_mass"] * 9.81
