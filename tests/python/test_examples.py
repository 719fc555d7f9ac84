"""The examples (examples/*.py) run as a user runs them, with --quick, in a subprocess; what they
print is checked against Pinocchio built from the same URDF, not against stored numbers: the
dynamics at the final state (RNEA(q, v, q̈) = Sᵀτ + J_cᵀf), Newton's law for the contact forces
(Σf = m (c̈ - g)), the CoM's displacement, the centres of pressure inside the soles, the feet
still. The C++ examples print the same names and are checked by the same functions
(test_cpp_package.py)."""

import numpy as np
import pinocchio as pin
import pytest

from script_output import run_script
from wbid.loading import MODELS, robots_dir
from wbid_helpers import pin_model

LWA = pin.LOCAL_WORLD_ALIGNED


def run_python_example(name: str) -> dict:
    return run_script(f"examples/{name}", "--quick", timeout=120)


def _model(name: str, reference: str):
    """Pinocchio's model of a bundled robot, its data, and the SRDF reference configuration."""
    model = pin_model(name)
    pin.loadReferenceConfigurations(model, str(robots_dir() / MODELS[name][1]), False)
    return model, model.createData(), model.referenceConfigurations[reference].copy()


def _com(model, data, q, v=None, a=None):
    """CoM (and its acceleration) by Pinocchio."""
    if v is None:
        return pin.centerOfMass(model, data, q).copy()
    pin.centerOfMass(model, data, q, v, a)
    return data.com[0].copy(), data.acom[0].copy()


def _kinematics(model, data, q):
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)


def _placement(model, data, q, frame):
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].copy()


def _check_dynamics(model, data, out, wrenches):
    """RNEA(q, v, q̈) = Sᵀτ + Σ J_frameᵀ w (LOCAL_WORLD_ALIGNED frame Jacobians: forces / wrenches
    in world axes at the frame origins), and Newton: Σ f = m (c̈ - g)."""
    q, v, qdd, tau = out["q"], out["v"], out["qdd"], out["tau"]
    rhs = np.zeros(model.nv)
    rhs[model.nv - len(tau):] = tau
    _kinematics(model, data, q)
    for frame, w in wrenches.items():
        J = pin.getFrameJacobian(model, data, model.getFrameId(frame), LWA)[:len(w)]
        rhs += J.T @ w
    lhs = pin.rnea(model, data, q, v, qdd)
    np.testing.assert_allclose(lhs, rhs, atol=1e-7 * (1.0 + np.abs(lhs).max()))
    if wrenches:
        _, acom = _com(model, data, q, v, qdd)
        mass = pin.computeTotalMass(model)
        total = sum(w[:3] for w in wrenches.values())
        np.testing.assert_allclose(total, mass * (acom - model.gravity.linear), atol=1e-7 * mass * 9.81)
        return total, mass


def check_arm(out: dict) -> None:
    model, data, q0 = _model("panda", "default")
    _check_dynamics(model, data, out, {})  # a fixed base: τ = M q̈ + h
    start = _placement(model, data, q0, "panda_hand_tcp").translation
    hand = _placement(model, data, out["q"], "panda_hand_tcp").translation
    np.testing.assert_allclose(out["hand_start"], start, atol=1e-12)
    assert abs(out["hand_error"] - np.linalg.norm(hand - out["target"])) < 1e-12
    distance = np.linalg.norm(out["target"] - start)
    assert distance > 0.3 and out["hand_error"] < 0.01 * distance  # it went 99 % of the way
    ratio = np.abs(out["tau"]) / model.effortLimit
    assert ratio.max() <= out["tau_ratio_max"] <= 1.0 + 1e-9  # torque limits held all along
    assert np.all(out["q"] >= model.lowerPositionLimit) and np.all(out["q"] <= model.upperPositionLimit)
    assert np.all(np.abs(out["v"]) <= model.velocityLimit + 1e-9)


def check_quadruped(out: dict) -> None:
    model, data, q0 = _model("hyq", "standing")
    feet = {f: out[f"f_{f}"] for f in ("lf_foot", "lh_foot", "rf_foot", "rh_foot")}
    total, mass = _check_dynamics(model, data, out, feet)
    assert abs(out["sum_fz"] - total[2]) < 1e-9 * mass and abs(out["m_g"] - mass * 9.81) < 1e-9 * mass
    c0, c = _com(model, data, q0), _com(model, data, out["q"])
    np.testing.assert_allclose(out["com_shift"], c - c0, atol=1e-12)
    assert abs(out["com_error"] - np.linalg.norm(c0 + out["com_shift_commanded"] - c)) < 1e-9
    assert np.linalg.norm(out["com_shift_commanded"]) >= 0.03 and out["com_error"] < 1e-3
    for foot, f in feet.items():
        assert f[2] > 0 and np.hypot(f[0], f[1]) <= 0.7 * f[2]  # inside the friction cone
        slip = _placement(model, data, out["q"], foot).translation - _placement(model, data, q0, foot).translation
        assert np.linalg.norm(slip) < 1e-4


def check_humanoid(out: dict) -> None:
    model, data, q0 = _model("talos", "half_sitting")
    soles = {"left": "left_sole_link", "right": "right_sole_link"}
    _check_dynamics(model, data, out, {sole: out[f"wrench_{side}"] for side, sole in soles.items()})
    c0, c = _com(model, data, q0), _com(model, data, out["q"])
    assert abs(out["com_error"] - np.linalg.norm(c0 + out["com_offset"] - c)) < 1e-9
    assert out["com_offset"][1] > 0.03 and out["com_error"] < 1e-3 and out["com_error_max"] < 2e-3
    half = out["sole_size"] / 2
    for side, sole in soles.items():
        M = _placement(model, data, out["q"], sole)
        w = out[f"wrench_{side}"]
        f, m = M.rotation.T @ w[:3], M.rotation.T @ w[3:]  # in the sole's frame
        cop = np.array([-m[1] / f[2], m[0] / f[2]])       # m = p × f at p = (x, y, 0)
        np.testing.assert_allclose(out[f"cop_{side}"], cop, atol=1e-9)
        assert f[2] > 0 and np.all(np.abs(cop) <= half) and np.all(out[f"cop_max_{side}"] <= half + 1e-9)
        M0 = _placement(model, data, q0, sole)
        assert np.linalg.norm(M.translation - M0.translation) < 1e-4
        assert np.linalg.norm(pin.log3(M0.rotation.T @ M.rotation)) < 1e-3


def test_arm_reach():
    check_arm(run_python_example("arm_reach.py"))


def test_quadruped_stand():
    check_quadruped(run_python_example("quadruped_stand.py"))


def test_humanoid_balance():
    out = run_python_example("humanoid_balance.py")
    check_humanoid(out)
    # the sway moved the load onto the left sole
    assert out["wrench_left"][2] > 2 * out["wrench_right"][2]


def test_mjcf_ant_stands():
    """gymnasium's Ant from its MJCF (wbid's model and MuJoCo's from one file) stands 1 s in
    MuJoCo: the same mass, the torso and feet still, the feet carrying the weight (MuJoCo's
    dynamics, the controller's forces)."""
    pytest.importorskip("gymnasium")
    out = run_python_example("mjcf_ant.py")
    assert out["model_check"] == 1.0  # masses, inertias, joint order, limits checked at start
    assert out["mass_wbid"] == pytest.approx(out["mass_mujoco"], rel=1e-12)
    assert out["torso_drift"] < 2e-3 and out["foot_slip_max"] < 2e-3
    assert out["contact_fz_over_mg"] == pytest.approx(1.0, abs=1e-3)
    assert out["qp_failures"] == 0 and 0 < out["tau_max"] < 150.0


def test_trot_mpc_example_trots():
    """The hand-made trot loop (planner → MPC → whole-body QP → MuJoCo): the command's speed is
    reached, the controller's forces follow the MPC's, and MuJoCo's contact forces carry the
    weight on average over the cruise (the CoM height is held: Newton's law vertically)."""
    out = run_python_example("trot_mpc.py")
    assert out["qp_failures"] == 0 and out["mpc_failures"] == 0 and out["base_height_end"] > 0.25
    assert out["mean_speed_cruise"] == pytest.approx(out["command_speed"], rel=0.05)
    assert out["sim_normal_force_over_weight"] == pytest.approx(1.0, abs=0.03)
    assert out["wbc_vs_mpc_force_rms_over_mean"] < 0.4
