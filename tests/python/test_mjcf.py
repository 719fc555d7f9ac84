"""A robot from MJCF (issue 12): wbid's model (``RobotModel.from_mjcf``) and MuJoCo's from the same
file — gymnasium's Ant, an MJCF a PyPI wheel ships (no download): structure, masses and inertias
(wbid.sim.model_check), armature, and at random states the mass matrix, bias forces, frame
placements and Jacobians against MuJoCo's (the joint map's conventions)."""

import importlib.util
import pathlib

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pin = pytest.importorskip("pinocchio")
_spec = importlib.util.find_spec("gymnasium")
if _spec is None:  # pragma: no cover - a test dependency (pyproject's [test])
    pytest.skip("gymnasium (its MJCF assets) is not installed", allow_module_level=True)

import wbid  # noqa: E402
from wbid.sim.conversions import JointMap  # noqa: E402
from wbid.sim.model_check import check_inertias  # noqa: E402

ANT = pathlib.Path(_spec.submodule_search_locations[0]) / "envs" / "mujoco" / "assets" / "ant.xml"


@pytest.fixture(scope="module")
def models():
    mj = mujoco.MjModel.from_xml_path(str(ANT))
    robot = wbid.RobotModel.from_mjcf(str(ANT))
    pin_model = pin.buildModelFromMJCF(str(ANT))
    return mj, robot, pin_model, JointMap.from_models(pin_model, mj)


def test_mjcf_model_is_the_simulators(models):
    mj, robot, pin_model, jm = models
    assert (robot.nq, robot.nv, robot.na) == (mj.nq, mj.nv, mj.nu) == (15, 14, 8)
    hinges = [mj.joint(j).name for j in range(mj.njnt) if mj.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert list(robot.actuated_joint_names) == hinges
    torso = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "torso")
    assert robot.mass == pytest.approx(mj.body_subtreemass[torso], rel=1e-12)
    check_inertias(pin_model, mj, torso)  # every moving body's mass, CoM and inertia
    np.testing.assert_allclose(pin_model.armature[6:], mj.dof_armature[6:], rtol=0, atol=0)
    assert mj.dof_armature[6:].min() == 1.0  # the Ant's joints: the check is not vacuous
    np.testing.assert_allclose(pin_model.upperPositionLimit[7:], mj.jnt_range[1:, 1], atol=1e-12)  # radians both


def test_mjcf_dynamics_and_kinematics_agree_with_mujoco(models):
    mj, robot, _, jm = models
    data = mujoco.MjData(mj)
    ctrl = wbid.Controller(robot)
    rng = np.random.default_rng(7)
    bodies = [b for b in range(1, mj.nbody) if mj.body(b).name]
    for _ in range(3):
        q = np.zeros(robot.nq)
        q[:3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = rng.uniform(mj.jnt_range[1:, 0], mj.jnt_range[1:, 1])
        v = rng.uniform(-1, 1, robot.nv)
        data.qpos[:] = jm.q_to_qpos(q)
        data.qvel[:] = jm.v_to_qvel(v, q)
        mujoco.mj_forward(mj, data)
        ctrl.update(q, v)
        st = ctrl.state
        M_mj = np.zeros((mj.nv, mj.nv))
        mujoco.mj_fullM(mj, data, M_mj)
        T = jm.velocity_map(q)  # qvel = T v
        M = np.asarray(st.M)
        np.testing.assert_allclose(T.T @ M_mj @ T, M, atol=1e-10 * np.abs(M).max())
        h_mj = jm.qfrc_to_pin(data.qfrc_bias + M_mj @ jm.a_to_qacc(np.zeros(robot.nv), q, v), q)
        np.testing.assert_allclose(np.asarray(st.h), h_mj, atol=1e-10 * np.abs(h_mj).max())
        for b in bodies:
            fid = robot.frame_id(mj.body(b).name)
            np.testing.assert_allclose(st.frame_position(fid), data.xpos[b], atol=1e-12)
            np.testing.assert_allclose(st.frame_rotation(fid), data.xmat[b].reshape(3, 3), atol=1e-12)
            jp, jr = np.zeros((3, mj.nv)), np.zeros((3, mj.nv))
            mujoco.mj_jacBody(mj, data, jp, jr, b)
            J = np.asarray(st.frame_jacobian(fid, wbid.Axes.World))
            np.testing.assert_allclose(J, np.vstack([jp, jr]) @ T, atol=1e-12)


def test_mjcf_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match="no MJCF file"):
        wbid.RobotModel.from_mjcf(str(tmp_path / "nosuch.xml"))
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body name='b'>")
    with pytest.raises(ValueError, match="cannot parse the MJCF"):
        wbid.RobotModel.from_mjcf(str(bad))
