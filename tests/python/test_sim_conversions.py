"""MuJoCo <-> Pinocchio conventions: round trips and agreement of the two dynamics libraries.

Both libraries load the same cleaned URDF text; at random states (joints within limits, random
base pose and velocities) mass matrix, bias forces, foot positions and foot Jacobians must agree
to 1e-9 once mapped with T = blkdiag(R, I3, P) (qvel = T v).
"""

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import random_state

from wbid.sim import MujocoSim
from wbid.sim.conversions import (
    JointMap,
    quat_wxyz_to_xyzw,
    quat_xyzw_to_matrix,
    quat_xyzw_to_wxyz,
)

ROBOTS = ["hyq", "solo12", "go2"]
N_STATES = 10
TOL = 1e-9


@pytest.fixture(scope="module", params=ROBOTS)
def sim(request):
    return MujocoSim(request.param)


def _set_mj_state(sim, q, v):
    sim.reset(q, v)  # runs mj_forward


# ------------------------------------------------------------------ pure conversions


def test_sim_quaternion_order_and_matrix():
    rng = np.random.default_rng(0)
    for _ in range(20):
        xyzw = rng.normal(size=4)
        xyzw /= np.linalg.norm(xyzw)
        wxyz = quat_xyzw_to_wxyz(xyzw)
        assert wxyz[0] == xyzw[3]
        np.testing.assert_array_equal(quat_wxyz_to_xyzw(wxyz), xyzw)
        R_pin = pin.Quaternion(xyzw[3], xyzw[0], xyzw[1], xyzw[2]).toRotationMatrix()
        np.testing.assert_allclose(quat_xyzw_to_matrix(xyzw), R_pin, atol=1e-14)
        R_mj = np.zeros(9)
        mujoco.mju_quat2Mat(R_mj, wxyz)
        np.testing.assert_allclose(R_mj.reshape(3, 3), R_pin, atol=1e-14)


def test_sim_joint_map_from_names_permutes_by_name():
    jm = JointMap.from_names(
        pin_joint_names=["a", "b", "c"],
        mj_joint_names=["c", "a", "b"],
        mj_qpos_adr=[7, 8, 9],
        mj_dof_adr=[6, 7, 8],
        mj_actuator_joints=["b", "c", "a"],
        nq_mj=10,
        nv_mj=9,
    )
    np.testing.assert_array_equal(jm.qpos_index, [8, 9, 7])
    np.testing.assert_array_equal(jm.qvel_index, [7, 8, 6])
    np.testing.assert_array_equal(jm.ctrl_index, [2, 0, 1])
    np.testing.assert_array_equal(jm.tau_to_ctrl(np.array([1.0, 2.0, 3.0])), [2.0, 3.0, 1.0])
    with pytest.raises(KeyError):
        JointMap.from_names(["a", "z"], ["a"], [7], [6], ["a"], 8, 7)


def test_sim_round_trips(sim):
    rng = np.random.default_rng(1)
    jm = sim.joint_map
    for _ in range(N_STATES):
        q, v = random_state(sim.pin_model, rng)
        np.testing.assert_allclose(jm.qpos_to_q(jm.q_to_qpos(q)), q, atol=1e-15)
        np.testing.assert_allclose(jm.qvel_to_v(jm.v_to_qvel(v, q), q), v, atol=1e-14)
        np.testing.assert_allclose(jm.v_to_qvel(v, q), jm.velocity_map(q) @ v, atol=1e-14)
        sim.reset(q, v)
        q2, v2 = sim.state()
        np.testing.assert_allclose(q2, q, atol=1e-15)
        np.testing.assert_allclose(v2, v, atol=1e-14)
        tau = rng.normal(size=sim.pin_model.nv - 6)
        np.testing.assert_allclose(jm.ctrl_to_tau(jm.tau_to_ctrl(tau)), tau)


def test_sim_joint_order_is_by_name(sim):
    m = sim.model
    for k, name in enumerate(sim.joint_map.joint_names):
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert m.jnt_qposadr[jid] == sim.joint_map.qpos_index[k]
        assert m.jnt_dofadr[jid] == sim.joint_map.qvel_index[k]
        aid = sim.joint_map.ctrl_index[k]
        assert m.actuator_trnid[aid, 0] == jid
    assert sim.joint_map.joint_names == tuple(sim.pin_model.names[2:])


def test_sim_torque_mapping_reaches_the_right_joint(sim):
    """tau (Pinocchio order) -> ctrl -> MuJoCo qfrc_actuator -> back equals tau."""
    rng = np.random.default_rng(2)
    q, v = random_state(sim.pin_model, rng)
    sim.reset(q, v)
    lim = sim.model.actuator_ctrlrange[:, 1]
    tau = rng.uniform(-0.5, 0.5, sim.model.nu) * lim[sim.joint_map.ctrl_index]
    sim.joint_map.tau_to_ctrl(tau, sim.data.ctrl)
    mujoco.mj_forward(sim.model, sim.data)
    gen = sim.joint_map.qfrc_to_pin(sim.data.qfrc_actuator, q)
    np.testing.assert_allclose(gen[6:], tau, atol=1e-12)
    np.testing.assert_allclose(gen[:6], 0.0, atol=1e-12)


# ------------------------------------------------------------------ dynamics agreement


def _errors(sim, q, v):
    pm = sim.pin_model
    pd = pm.createData()
    m, d, jm = sim.model, sim.data, sim.joint_map
    _set_mj_state(sim, q, v)
    T = jm.velocity_map(q)
    errs = {}

    M_mj = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M_mj)
    M_pin = pin.crba(pm, pd, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    errs["M"] = np.abs(T.T @ M_mj @ T - M_pin).max()

    # qfrc_bias is the force at qacc = 0, which is not a = 0 (T depends on q).
    a0 = jm.qacc_to_a(np.zeros(m.nv), q, v)
    h_pin = pin.rnea(pm, pd, q, v, a0)
    errs["bias"] = np.abs(jm.qfrc_to_pin(d.qfrc_bias, q) - h_pin).max()
    nle = pin.rnea(pm, pd, q, v, np.zeros(pm.nv))
    nle_mj = jm.qfrc_to_pin(d.qfrc_bias + M_mj @ jm.a_to_qacc(np.zeros(pm.nv), q, v), q)
    errs["rnea(q,v,0)"] = np.abs(nle_mj - nle).max()
    np.testing.assert_allclose(jm.qacc_to_a(jm.a_to_qacc(a0 + 1.0, q, v), q, v), a0 + 1.0)

    pin.computeJointJacobians(pm, pd, q)
    pin.framesForwardKinematics(pm, pd, q)
    e_pos = e_jac = 0.0
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    for foot, pos in sim.foot_positions().items():
        fid = pm.getFrameId(foot)
        e_pos = max(e_pos, np.abs(pd.oMf[fid].translation - pos).max())
        mujoco.mj_jacSite(m, d, jacp, jacr, sim._foot_site[foot])
        J_pin = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
        e_jac = max(e_jac, np.abs(np.vstack([jacp, jacr]) @ T - J_pin).max())
    errs["foot_pos"] = e_pos
    errs["foot_jac"] = e_jac
    return errs


def test_sim_dynamics_agree_with_pinocchio(sim):
    rng = np.random.default_rng(3)
    worst = {}
    for _ in range(N_STATES):
        q, v = random_state(sim.pin_model, rng)
        for k, e in _errors(sim, q, v).items():
            worst[k] = max(worst.get(k, 0.0), e)
    print(f"\n{sim.config.name}: max |error| " + ", ".join(f"{k} {e:.1e}" for k, e in worst.items()))
    for k, e in worst.items():
        assert e < TOL, f"{sim.config.name} {k}: {e:.3e}"


def test_sim_masses_agree(sim):
    assert sim.total_mass == pytest.approx(pin.computeTotalMass(sim.pin_model), rel=1e-12)
