"""The tutorial's arm chapters (examples/tutorial/01_joint_space.py, 02_task_space.py,
03_limits.py) run as a reader runs them, with --quick, in a subprocess; what they print is checked
against references of their own, never against stored numbers: Pinocchio's RNEA, Jacobians and
mass matrix built here from the URDF (the closed forms of joint-space, task-space and
operational-space inverse dynamics), the exact solution of the designed error dynamics, and the
URDF's limits against the joint trajectories MuJoCo simulated."""

import numpy as np
import pinocchio as pin
import pytest

from script_output import run_script
from wbid.loading import MODELS, robots_dir

HAND = "panda_hand_tcp"
LWA = pin.LOCAL_WORLD_ALIGNED


def run(script: str, *args: str) -> dict:
    return run_script(f"examples/tutorial/{script}", "--quick", *args, timeout=120)


@pytest.fixture(scope="module")
def panda():
    model = pin.buildModelFromUrdf(str(robots_dir() / MODELS["panda"][0]))
    return model, model.createData()


def mass_matrix(model, data, q):
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


# ---------------------------------------------------------------------------------------------
# 01_joint_space

def ideal_loop(out, steps):
    """q − q_ref of the ideal closed loop q̈ = q̈_des, integrated as MuJoCo does (semi-implicit
    Euler: q̇ first, then q) from rest at q0 + e0: what computed torque on an exact model gives."""
    q0, A, T, dt = out["q0"], out["amplitude"], out["period"], float(out["timestep"])
    kp, kd = float(out["kp"]), float(out["kd"])
    w = 2 * np.pi / T
    q, v = q0 + out["e0"], np.zeros_like(q0)
    errors = []
    for k in range(steps + 1):
        t = k * dt
        q_ref, v_ref, a_ref = q0 + A * (1 - np.cos(w * t)), A * w * np.sin(w * t), A * w * w * np.cos(w * t)
        errors.append(q - q_ref)
        v = v + dt * (a_ref + kp * (q_ref - q) + kd * (v_ref - v))
        q = q + dt * v
    return np.array(errors)


def test_joint_space_chapter(panda, tmp_path):
    model, data = panda
    out = run("01_joint_space.py", "--plot", str(tmp_path / "joint.png"))
    assert (tmp_path / "joint.png").stat().st_size > 10_000

    # One tick: wbid's τ (both formulations) and the script's KKT solve = RNEA(q, v, q̈_des).
    q, v = out["tick_q"], out["tick_v"]
    kp, kd = float(out["kp"]), float(out["kd"])
    qdd_des = out["tick_a_ref"] + kp * (out["tick_q_ref"] - q) + kd * (out["tick_v_ref"] - v)
    tau = pin.rnea(model, data, q, v, qdd_des)
    scale = 1.0 + np.abs(tau).max()
    assert np.abs(tau).max() > 10.0                       # a state where the dynamics matter
    for name in ("tau_wbid", "tau_wbid_full", "tau_kkt"):
        np.testing.assert_allclose(out[name], tau, rtol=0, atol=1e-9 * scale, err_msg=name)
    np.testing.assert_allclose(out["qdd_wbid"], qdd_des, rtol=0, atol=1e-9 * (1 + np.abs(qdd_des).max()))
    assert out["diff_wbid_rnea"] < 1e-9 * scale
    # The default regularisation ε ‖q̈‖² answers q̈_des / (1 + ε).
    eps = float(out["default_regularization"])
    assert eps > 0
    np.testing.assert_allclose(out["qdd_wbid_default_reg"], qdd_des / (1 + eps), rtol=1e-12, atol=1e-12)
    # The QPs: reduced y = q̈ (no equality on a fixed base), full y = (q̈, τ) with nv equalities.
    np.testing.assert_array_equal(out["qp_reduced_size"], [model.nv, 0, 0])
    np.testing.assert_array_equal(out["qp_full_size"], [2 * model.nv, model.nv, 0])

    # Tracking in MuJoCo: the errors are those of the ideal loop q̈ = q̈_des (the plant is the
    # model: computed torque cancels it) ...
    dt = float(out["timestep"])
    samples = {float(k[len("error_t"):]): out[k] for k in out if k.startswith("error_t")}
    ideal = ideal_loop(out, int(round(max(samples) / dt)))
    for t, err in samples.items():
        np.testing.assert_allclose(err, ideal[int(round(t / dt))], rtol=0, atol=1e-4, err_msg=f"t = {t}")
    # ... and, up to the integrator's lag, of the continuous design e0 (1 + ω t) e^(−ω t).
    omega = np.sqrt(kp)
    assert abs(kd - 2 * omega) < 1e-12                    # critically damped
    lag = float(out["lag_estimate"])
    assert 1e-4 < lag < 2e-3
    for t, err in samples.items():
        np.testing.assert_allclose(err, out["e0"] * (1 + omega * t) * np.exp(-omega * t), rtol=0, atol=lag)
    assert np.abs(out["e0"]).max() > 0.09 and out["error_late_max"] < lag
    assert out["tau_ratio_max"] < 1.0                     # MuJoCo never clamped a torque


# ---------------------------------------------------------------------------------------------
# 02_task_space

def hand_problem(model, data, out):
    """J, b = ẍ_ref − J̇ q̇ of the hand's pose task, q̈_p of the posture, M and h, by Pinocchio."""
    q, v = out["tick_q"], out["tick_v"]
    fid = model.getFrameId(HAND)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, LWA)
    oMf = data.oMf[fid].copy()
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    drift = pin.getFrameClassicalAcceleration(model, data, fid, LWA).vector   # J̇ q̇
    twist = pin.getFrameVelocity(model, data, fid, LWA).vector
    error = np.concatenate([out["p_des"] - oMf.translation, pin.log3(out["R_des"] @ oMf.rotation.T)])
    b = out["a_des"] + out["kp"] * error + out["kd"] * (out["v_des"] - twist) - drift
    qdd_p = out["kp_posture"] * (out["posture_q_ref"] - q) - out["kd_posture"] * v
    return J, b, qdd_p, mass_matrix(model, data, q), pin.nonLinearEffects(model, data, q, v)


def test_task_space_chapter(panda, tmp_path):
    model, data = panda
    out = run("02_task_space.py", "--plot", str(tmp_path / "task.png"))
    assert (tmp_path / "task.png").stat().st_size > 10_000
    J, b, qdd_p, M, h = hand_problem(model, data, out)
    n = model.nv
    assert np.linalg.norm(b) > 1.0 and np.linalg.norm(qdd_p) > 1.0   # both tasks ask something

    def weighted(r):  # the weighted least squares' closed form, as torques
        return M @ np.linalg.solve(J.T @ J + r * np.eye(n), J.T @ b + r * qdd_p) + h

    scale = 1.0 + np.abs(h).max()
    r = float(out["weighted_ratio"])
    np.testing.assert_allclose(out["tau_weighted"], weighted(r), rtol=0, atol=1e-9 * scale)
    # Priorities: the hand's row exactly, the posture projected on its null space.
    Jp = np.linalg.pinv(J)
    tau_strict = M @ (Jp @ b + (np.eye(n) - Jp @ J) @ qdd_p) + h
    np.testing.assert_allclose(out["tau_priority"], tau_strict, rtol=0, atol=1e-9 * scale)
    # Operational space (Khatib): Jᵀ Λ b + h + N̄ᵀ M q̈_p, against wbid's kinetic-metric hierarchy.
    Minv = np.linalg.inv(M)
    Lam = np.linalg.inv(J @ Minv @ J.T)
    Nbar_T = np.eye(n) - J.T @ Lam @ J @ Minv
    tau_osc = J.T @ Lam @ b + h + Nbar_T @ M @ qdd_p
    np.testing.assert_allclose(out["tau_kinetic_priority"], tau_osc, rtol=0, atol=1e-9 * scale)
    # ... which differs from the Euclidean hierarchy, in the hand's null space only.
    assert np.abs(tau_osc - tau_strict).max() > 0.1
    np.testing.assert_allclose(J @ Minv @ (tau_osc - h), b, atol=1e-9 * (1 + np.abs(b).max()))

    # The sweep: each τ is the weighted closed form (to its conditioning, ∝ 1/r), its hand
    # residual falls like r, and τ tends to the strict one like r.
    ratios, taus = out["sweep_ratio"], out["sweep_tau"]
    assert len(ratios) >= 6 and ratios.min() <= 1e-6 and ratios.max() >= 1.0
    for r, tau in zip(ratios, taus):
        np.testing.assert_allclose(tau, weighted(r), rtol=0, atol=scale * max(1e-10, 1e-15 / r),
                                   err_msg=f"r = {r}")
    residual = np.linalg.norm(np.linalg.solve(M, (taus - h).T).T @ J.T - b, axis=1)
    np.testing.assert_allclose(out["sweep_hand_residual"], residual, rtol=1e-6, atol=1e-12)
    small = ratios <= 1e-3
    slope = residual[small] / ratios[small]
    assert slope.max() < 1.05 * slope.min()               # ∝ r
    to_strict = np.abs(taus - tau_strict).max(axis=1)
    np.testing.assert_allclose(out["sweep_tau_to_priority"], to_strict, rtol=1e-6, atol=1e-9)
    assert np.all(np.diff(to_strict) < 0) and to_strict[-1] < 1e-4

    # The reach, integrated on the model: the final hand error from the final q (Pinocchio's
    # forward kinematics), smaller with the posture's weight, none left with priorities.
    fid = model.getFrameId(HAND)
    q0 = out["posture_q_ref"]
    pin.framesForwardKinematics(model, data, q0)
    target = data.oMf[fid].translation + out["reach_offset"]
    final = {}
    for tag in ("0.1", "0.01", "0.0001", "priority"):
        pin.framesForwardKinematics(model, data, out[f"reach_{tag}_q_final"])
        final[tag] = np.linalg.norm(data.oMf[fid].translation - target)
        assert abs(out[f"reach_{tag}_error_final"] - final[tag]) < 1e-12
    assert 3 < final["0.1"] / final["0.01"] < 30 and 30 < final["0.01"] / final["0.0001"] < 300
    assert final["priority"] < 1e-4 and out["reach_priority_error_max"] < 1e-3
    assert final["0.1"] > 0.01                            # a heavy posture holds the hand back


# ---------------------------------------------------------------------------------------------
# 03_limits

def test_limits_chapter(panda, tmp_path):
    model, data = panda
    out = run("03_limits.py", "--plot", str(tmp_path / "limits.png"))
    assert (tmp_path / "limits.png").stat().st_size > 10_000
    # The limits of joint 1 from the URDF, by Pinocchio.
    q_max, v_max, tau_max = model.upperPositionLimit[0], model.velocityLimit[0], model.effortLimit[0]
    np.testing.assert_allclose(out["joint_limits_urdf"], [q_max, v_max, tau_max], rtol=0, atol=1e-12)
    dT = float(out["dT"])
    overshoot = np.exp(-0.75 * np.pi) / np.sqrt(2) * v_max      # per second of horizon
    for tag in "ABC":
        assert out[f"{tag}_qp_failures"] == 0
        assert out[f"{tag}_tau_ratio_max"] <= 1 + 1e-9          # wbid's torques, every joint

    # A, torque limits only: τ₁ saturates (the first tick's answer is the dynamics at the bound)
    # and the joint runs through its limit at many times its velocity limit.
    q, v, qdd, tau = out["A_first_q"], out["A_first_v"], out["A_first_qdd"], out["A_first_tau"]
    np.testing.assert_allclose(pin.rnea(model, data, q, v, qdd), tau, rtol=0, atol=1e-9 * tau_max)
    assert abs(tau[0] - tau_max) < 1e-9 and abs(out["A_tau_max"] - tau_max) < 1e-9
    assert out["A_torque_binding"] > 0.01
    assert out["A_q_max"] > q_max + 0.5 and out["A_v_max"] > 4 * v_max

    # B, + velocity and position limits over dT: the velocity limit holds and binds, the position
    # bound brakes the joint and lets it pass the limit by about 0.067 v_max dT (the binding
    # bound's second-order law), never more.
    assert v_max * (1 - 1e-4) < out["B_v_max"] <= v_max + 1e-9
    assert out["B_velocity_binding"] > 0.3 and out["B_position_binding"] > 0.1
    assert 0.8 * overshoot * dT < out["B_q_max"] - q_max <= 1.02 * overshoot * dT

    # C, + an acceleration limit and the position bounds moved in by that overshoot: the joint
    # stops before its URDF limit, close to it, within every limit (measured in MuJoCo).
    a_max = float(out["acc_limit"])
    np.testing.assert_allclose(out["margin"], overshoot * dT, rtol=1e-12)
    assert q_max - 2e-3 < out["C_q_max"] <= q_max
    assert a_max * (1 - 1e-3) < out["C_qdd_max"] <= a_max * (1 + 1e-4)
    assert v_max * (1 - 1e-4) < out["C_v_max"] <= v_max + 1e-9
    assert out["C_acceleration_binding"] > 0 and out["C_position_binding"] > 0.1

    # The horizon: the overshoot grows with dT and stays under the prediction; the braking
    # torque falls with it; at 10 ms the start (v_max / dT = 217 rad/s²) saturates τ₁.
    dts, over = out["sweep_dT"], out["sweep_overshoot"]
    np.testing.assert_allclose(out["sweep_predicted"], overshoot * dts, rtol=1e-12)
    assert np.all(over <= 1.02 * overshoot * dts) and np.all(over >= 0.5 * overshoot * dts)
    assert np.all(np.diff(over) > 0) and np.all(np.diff(out["sweep_braking_tau_max"]) < 0)
    assert dts[0] <= 0.01 and out["sweep_torque_binding"][0] > 0 and out["sweep_torque_binding"][-1] == 0
