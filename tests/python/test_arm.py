"""Arms in MuJoCo (fixed base): the simulator against Pinocchio, joint-space and task-space
inverse dynamics tracking, torque limits that bind."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from wbid.arm import run_arm
from wbid.robots import CONFIG_DIR, load_config
from wbid.sim import MujocoSim
from wbid.sim.fixed_base import FixedBaseJointMap


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_arm_sim_dynamics_is_pinocchios(name):
    """No free joint: q and v are the joints; MuJoCo's mass matrix and bias forces equal
    Pinocchio's at a random state, and the state round-trips."""
    sim = MujocoSim(name)
    model = sim.pin_model
    assert isinstance(sim.joint_map, FixedBaseJointMap) and model.nq == model.nv == sim.model.nv
    rng = np.random.default_rng(5)
    q = np.clip(pin.randomConfiguration(model), -2.0, 2.0)
    v = rng.normal(0.0, 0.5, model.nv)
    sim.reset(q, v)
    q2, v2 = sim.state()
    np.testing.assert_allclose(q2, q, atol=1e-15)
    np.testing.assert_allclose(v2, v, atol=1e-15)
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    M_mj = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(sim.model, sim.data, M_mj)
    T = sim.joint_map.velocity_map(q)
    np.testing.assert_allclose(T.T @ M_mj @ T, M, atol=1e-12 * np.abs(M).max())
    h = pin.rnea(model, data, q, v, np.zeros(model.nv))
    np.testing.assert_allclose(sim.joint_map.qfrc_to_pin(sim.data.qfrc_bias, q), h, atol=1e-10 * np.abs(h).max())


def test_arm_task_space_reaches_its_target():
    """UR5, the tool along a quintic to 0.25 m ahead and 0.15 m up in 1 s: within 1 mm of its
    reference all along (computed torque on the exact model) and of the target at the end."""
    r = run_arm("ur5", 2.0, "task", (0.25, 0.0, 0.15))
    s = r.summary
    assert r.ok, r.verdict
    assert s["hand_track_err_max"] < 1e-3 and s["hand_err_final"] < 1e-3
    assert s["tau_saturated_fraction"] == 0.0


def test_arm_joint_space_tracks_every_joint():
    r = run_arm("panda", 1.0, "joint")
    assert r.ok, r.verdict
    assert r.summary["joint_err_max"] < 2e-3


def test_arm_torque_limits_bind_and_hold(tmp_path):
    """UR5 with 20 N m on every joint, less than its shoulder needs against gravity: the
    torques stay within the limit (saturated), the QP never fails, the tracking suffers."""
    path = tmp_path / "weak_ur5.toml"
    text = (CONFIG_DIR / "ur5.toml").read_text()
    path.write_text(text.replace("\n[reference_joints]", "\n[joints]\neffort = 20.0\n\n[reference_joints]"))
    r = run_arm(load_config(path), 0.5, "joint")
    s = r.summary
    assert s["qp_failures"] == 0
    assert s["tau_ratio_max"] <= 1.0 + 1e-9 and s["tau_saturated_fraction"] > 0.5
    assert s["joint_err_max"] > 0.05
    assert not r.ok  # judged: saturated on more than 5 % of the ticks


def test_arm_config_errors(tmp_path):
    path = tmp_path / "bad.toml"
    for text, message in (('urdf = "ur_description/urdf/ur5_robot.urdf"\nbase = "welded"\n', "base must be"),
                          ('urdf = "ur_description/urdf/ur5_robot.urdf"\nbase = "fixed"\nfoot_frames = ["tool0"]\n'
                           '[reference_joints]\nelbow_joint = 1.0\n', "no foot_frames")):
        path.write_text(text)
        with pytest.raises(ValueError, match=message):
            load_config(path)
    with pytest.raises(ValueError, match="not an arm"):
        run_arm("hyq", 0.1)
