"""Humanoids on soles in MuJoCo (Talos, G1): configs, sole geometry, the simulator against
Pinocchio, standing balance and a hand reaching with weights or strict priorities."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from wbid.reach import Reach
from wbid.robots import load_config, reference_configuration
from wbid.sim import MujocoSim
from wbid.stand import run_stand

HUMANOIDS = ["talos", "g1"]


@pytest.fixture(scope="module", params=HUMANOIDS)
def sim(request):
    return MujocoSim(request.param)


def _sole_corners(cfg, model, data, foot):
    """World corners of a sole from Pinocchio: the SurfaceContact's points."""
    length, width = cfg.sole_size
    M = data.oMf[model.getFrameId(foot)]
    return np.array([M.act(np.array([sx * length / 2, sy * width / 2, 0.0]))
                     for sx in (-1, 1) for sy in (-1, 1)])


def test_humanoid_sole_box_bottom_is_the_contacts_rectangle(sim):
    """MuJoCo's sole geoms are boxes whose bottom corners are the controller's contact points
    (Pinocchio frames), and at the reference posture they rest on the floor."""
    cfg, m, d = sim.config, sim.model, sim.data
    q = reference_configuration(cfg, sim.pin_model)
    sim.reset(q)
    pdata = sim.pin_model.createData()
    pin.framesForwardKinematics(sim.pin_model, pdata, q)
    lowest = []
    for foot in cfg.foot_frames:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{foot}_sphere")
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        R, c, h = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], m.geom_size[g]
        mj = np.array([c + R @ (np.array([sx, sy, -1.0]) * h) for sx in (-1, 1) for sy in (-1, 1)])
        np.testing.assert_allclose(mj, _sole_corners(cfg, sim.pin_model, pdata, foot), atol=1e-9)
        # on the floor, flat to 0.3 mm (Talos's half_sitting soles roll by 1.7 mrad: 0.22 mm)
        np.testing.assert_allclose(mj[:, 2] - mj[:, 2].min(), 0.0, atol=3e-4)
        lowest.append(mj[:, 2].min())
    assert min(lowest) == pytest.approx(0.0, abs=1e-9) and max(lowest) < 3e-4


def test_humanoid_sim_dynamics_is_pinocchios(sim):
    """Mass matrix, bias forces and sole placements of MuJoCo against Pinocchio at a random
    configuration and velocity (the joint map's conventions)."""
    rng = np.random.default_rng(3)
    model = sim.pin_model
    q = pin.randomConfiguration(model, -0.3 * np.ones(model.nq), 0.3 * np.ones(model.nq))
    q[7:] = np.clip(q[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    v = rng.normal(0.0, 0.5, model.nv)
    sim.reset(q, v)
    q, v = sim.state()
    data = model.createData()
    M_pin = pin.crba(model, data, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    h_pin = pin.rnea(model, data, q, v, np.zeros(model.nv))
    M_mj = np.zeros((sim.model.nv, sim.model.nv))
    mujoco.mj_fullM(sim.model, sim.data, M_mj)
    jm = sim.joint_map
    T = jm.velocity_map(q)  # qvel = T v
    np.testing.assert_allclose(T.T @ M_mj @ T, M_pin, atol=1e-9 * np.abs(M_pin).max())
    # rnea(q, v, 0) = T^T (qfrc_bias + M_mj a_to_qacc(0)) (MuJoCo's bias is at qacc = 0)
    h_mj = jm.qfrc_to_pin(sim.data.qfrc_bias + M_mj @ jm.a_to_qacc(np.zeros(model.nv), q, v), q)
    np.testing.assert_allclose(h_mj, h_pin, atol=1e-9 * np.abs(h_pin).max())
    pin.framesForwardKinematics(model, data, q)
    for foot, p in sim.foot_positions().items():
        np.testing.assert_allclose(p, data.oMf[model.getFrameId(foot)].translation, atol=1e-9)


@pytest.mark.parametrize("name", HUMANOIDS)
def test_humanoid_stands_on_its_soles(name):
    """0.5 s of standing in MuJoCo: the soles carry the weight, nothing slides or drifts."""
    r = run_stand(name, 0.5, verbose=False)
    s = r.summary
    assert r.ok, r.verdict
    assert s["total_fz_over_mg"] == pytest.approx(1.0, abs=0.01)
    assert s["com_drift"] < 5e-4 and s["foot_slip_max"] < 1e-4 and s["torque_jump_max"] < 5.0


@pytest.fixture(scope="module")
def talos_reach():
    """Talos's left hand reaching 1.2 m ahead (out of reach) for 1 s, weights then priorities."""
    reach = Reach(offset=(1.2, 0.0, 0.1))
    return {p: run_stand("talos", 1.0, reach=reach, priorities=p, verbose=False) for p in (False, True)}


def test_humanoid_reach_out_of_reach_priorities_keep_the_com(talos_reach):
    """Weights: the hand drags the CoM tens of mm over the soles; CoM ≻ trunk ≻ hand ≻ posture:
    the CoM stays within 0.5 mm, the hand gets within 0.25 m of the weighted one's closest."""
    weights, priorities = talos_reach[False].summary, talos_reach[True].summary
    for s in (weights, priorities):
        assert not s["fell"] and s["qp_failures"] == 0
        assert s["hand_err_min"] < s["hand_err_start"] - 0.4  # the hand did move towards it
    assert weights["com_err_xy_max"] > 0.02
    assert priorities["com_err_xy_max"] < 5e-4
    assert priorities["hand_err_min"] < weights["hand_err_min"] + 0.25
    # the hierarchy's tolerance (Reach.hierarchy_tolerance 1e-3): 160 N m jumps when exact
    assert priorities["torque_jump_max"] < 30.0
    assert talos_reach[True].title == "reach (priorities)"


def test_humanoid_reach_within_reach_g1():
    """G1's hand reaches a target within reach (0.25 m ahead, 0.15 m up) to 2 cm in 1.5 s, the
    CoM kept within 1 mm."""
    r = run_stand("g1", 1.5, reach=Reach(offset=(0.25, 0.0, 0.15)), priorities=True, verbose=False)
    assert r.ok, r.verdict
    assert r.summary["hand_err_final"] < 0.02 and r.summary["com_err_xy_max"] < 1e-3


def test_humanoid_config_errors(tmp_path):
    base = 'urdf = "talos_data/robots/talos_reduced.urdf"\nsrdf = "talos_data/srdf/talos.srdf"\n' \
           'reference = "half_sitting"\nfoot_frames = ["left_sole_link", "right_sole_link"]\n' \
           'trunk_link = "torso_2_link"\n'
    cases = {
        'foot_shape = "sole"\n': "sole_size",
        'foot_shape = "disc"\n': "foot_shape must be one of",
        'sole_size = [0.2, 0.1]\nfoot_radius = 0.02\n': "sole_size needs",
        'foot_shape = "sole"\nsole_size = [0.2, 0.1]\nfoot_radius = 0.02\n': "foot_radius must be 0",
        '': "foot_radius",
        'foot_shape = "sole"\nsole_size = [0.2, 0.1]\n[extra_frames.x]\nparent = 3\n': "extra_frames.x",
    }
    for extra, message in cases.items():
        path = tmp_path / "bad.toml"
        path.write_text(base + extra)
        with pytest.raises(ValueError, match=message):
            load_config(path)
    path.write_text(base + 'foot_shape = "sole"\nsole_size = [0.2, 0.1]\n'
                           '[extra_frames.left_sole_link]\nparent = "leg_left_6_link"\n')
    with pytest.raises(ValueError, match="already has a link"):
        load_config(path).urdf_text()
