"""URDF Coulomb joint friction (MuJoCo frictionloss) compensated by the walking controller
(wbid.joint_friction, WalkController friction_compensation), measured on Go1's crawl."""

import functools
import pathlib

import numpy as np
import pytest

from wbid.joint_friction import FRICTION_EPS, friction_compensation, joint_friction
from wbid.robots import load_config
from wbid.sim import MujocoSim
from wbid.walk import WalkController, run_walk

GO1 = pathlib.Path(__file__).resolve().parents[2] / "examples" / "configs" / "go1.toml"

_URDF = """<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <dynamics damping="0.1" friction="0.3"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/></joint></robot>"""


def test_joint_friction_reads_the_urdf():
    np.testing.assert_array_equal(joint_friction(_URDF, ["j2", "j1", "nope"]), [0.0, 0.3, 0.0])


def test_friction_compensation_is_a_smoothed_sign():
    f = np.array([0.2, 0.2, 0.2, 0.2])
    tau = friction_compensation(f, np.array([2.0, -2.0, 0.0, FRICTION_EPS]))
    np.testing.assert_allclose(tau[:2], [0.2, -0.2], rtol=1e-12)  # Coulomb when moving
    assert tau[2] == 0.0 and tau[3] == pytest.approx(0.2 * np.tanh(1.0))
    # at rest, the commanded acceleration gives the direction of the coming motion
    tau = friction_compensation(f[:2], np.zeros(2), qddot=np.array([50.0, -50.0]), lead=0.01)
    np.testing.assert_allclose(tau, [0.2 * np.tanh(10.0), -0.2 * np.tanh(10.0)])
    with pytest.raises(ValueError):
        friction_compensation(f, f, eps=0.0)


@pytest.fixture(scope="module")
def go1_sim():
    """One Go1 simulator for the module (building it compiles its meshes: ≈ 2 s each time;
    run_walk resets it, mj_resetData, at the start of every walk)."""
    return MujocoSim(load_config(GO1))


def test_walk_controller_takes_the_friction_of_the_simulated_urdf(go1_sim):
    cfg, sim = go1_sim.config, go1_sim
    wc = WalkController(cfg, sim.urdf_text)
    # the simulator's frictionloss, joint by joint in the controller's order
    np.testing.assert_array_equal(wc.friction, sim.model.dof_frictionloss[sim.joint_map.qvel_index])
    np.testing.assert_array_equal(wc.friction, 0.2)
    assert not np.any(WalkController(cfg, sim.urdf_text, friction_compensation=False).friction)


def test_friction_compensation_restores_go1_crawl_tracking(go1_sim):
    """One Go1 crawl cycle with 0.2 N m of MuJoCo frictionloss on every joint: compensated, every
    swing foot tracks to the frictionless robot's ≈ 0.6 mm. Without compensation the swing foot
    lags ≥ 5 mm (14.6 mm in the first step, 16.0 mm over the cycle): that run stops after the
    first step (1.4 s; CI time), and the CoM errors are compared over those same ticks."""
    cfg = go1_sim.config
    runs = {}
    for comp, max_time in ((False, 1.4), (True, None)):
        factory = functools.partial(WalkController, friction_compensation=comp)
        runs[comp] = run_walk(cfg, steps=4, progress=False, controller_factory=factory, max_time=max_time,
                              sim=go1_sim)
    off, on = runs[False].summary, runs[True].summary
    assert not off["fell"] and not on["fell"]
    sf = runs[False].logs["swing_foot"]
    assert sf.max() >= 0 and sf[-1] < 0  # the uncompensated run swung a foot and set it down
    assert off["swing_err_max"] > 5e-3, off
    assert on["swing_err_max"] < 1.2e-3, on
    assert set(np.unique(runs[True].logs["swing_foot"])) == {-1, 0, 1, 2, 3}  # every foot swung
    n = len(sf)  # both runs are the same plan: the compensated one's CoM error over the first step
    L = runs[True].logs
    on_first = np.sqrt(np.mean(np.sum((L["com"][:n, :2] - L["com_ref"][:n, :2]) ** 2, axis=1)))
    assert on_first < 0.5 * off["com_err_xy_rms"], (on_first, off)
    assert on["com_err_xy_rms"] < 0.5 * off["com_err_xy_rms"], (on, off)
