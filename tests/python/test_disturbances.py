"""Plant disturbances (wbid.sim.disturbances) against independent references: a payload against
the same mass as a welded MuJoCo body, the floor friction against the sliding threshold of a
box, the push trigger and direction against the planner phase that triggers it, a slope's
gravity vector."""

from __future__ import annotations

import math
import types

import mujoco
import numpy as np
import pytest

from wbid.sim.disturbances import FloorFriction, Payload, Push, Slope, StepTerrain, set_floor_friction


@pytest.fixture(scope="module")
def sim():
    from wbid.sim import MujocoSim

    return MujocoSim("hyq")


def _mass_matrix(model, data):
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    return M


def test_payload_equals_a_welded_body():
    from wbid.sim import MujocoSim

    sim = MujocoSim("hyq")
    offset, mass, radius = np.array([0.2, -0.1, 0.05]), 10.0, 0.05
    # reference: the same payload as a child body of the trunk in the MuJoCo spec
    trunk = sim.spec.body(mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_BODY, sim.base_body))
    child = trunk.add_body(name="payload", pos=list(sim.model.body_ipos[sim.base_body] + offset))
    child.mass, child.ipos, child.inertia = mass, [0, 0, 0], [0.4 * mass * radius**2] * 3
    child.explicitinertial = True
    ref = sim.spec.compile()
    ref_data = mujoco.MjData(ref)
    p = Payload(mass, offset=tuple(offset), radius=radius)
    p.setup(sim)
    q = sim.data.qpos.copy()
    q[3:7] = [0.9, 0.1, -0.3, 0.2] / np.linalg.norm([0.9, 0.1, -0.3, 0.2])  # a tilted trunk
    q[7:] += 0.1
    sim.data.qpos[:] = q
    ref_data.qpos[:] = q
    mujoco.mj_forward(sim.model, sim.data)
    mujoco.mj_forward(ref, ref_data)
    assert np.allclose(_mass_matrix(sim.model, sim.data), _mass_matrix(ref, ref_data), atol=1e-10)
    assert np.allclose(sim.data.qfrc_bias, ref_data.qfrc_bias, atol=1e-9)
    assert sim.total_mass == pytest.approx(ref.body_subtreemass[sim.base_body])
    assert p.record()["applied"] and p.record()["trunk_mass"][1] - p.record()["trunk_mass"][0] == pytest.approx(mass)


def test_floor_friction_sets_the_contact_mu(sim):
    FloorFriction(0.3).setup(sim)
    q, _ = sim.state()
    q[2] -= 0.002  # feet into the floor
    sim.reset(q)
    mus = [sim.data.contact[i].friction[0] for i in range(sim.data.ncon)]
    assert len(mus) == 4 and np.allclose(mus, 0.3)


_BOX = """
<mujoco>
  <option timestep="0.001" cone="elliptic" impratio="100" integrator="implicitfast"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" priority="1" friction="1.0 0.005 0.0001"/>
    <body name="box" pos="0 0 0.1">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1" mass="2" friction="0.2 0.005 0.0001"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.mark.parametrize("ratio", [0.9, 1.1])
def test_floor_friction_sliding_threshold_of_a_box(ratio):
    """A horizontal force F on a box slides it iff F > μ m g, with μ the requested one (not the
    floor's 1.0 of higher priority, nor the box's 0.2)."""
    model = mujoco.MjModel.from_xml_string(_BOX)
    data = mujoco.MjData(model)
    mu, m, g = 0.4, 2.0, 9.81
    set_floor_friction(model, mu)
    for _ in range(200):  # settle
        mujoco.mj_step(model, data)
    x0, T = data.qpos[0], 0.5
    force = ratio * mu * m * g
    data.xfrc_applied[1, 0] = force
    for _ in range(int(T / model.opt.timestep)):
        mujoco.mj_step(model, data)
    moved = data.qpos[0] - x0
    if ratio < 1:
        assert abs(moved) < 1e-3
    else:
        expected = 0.5 * (force - mu * m * g) / m * T**2  # 0.049 m
        assert moved == pytest.approx(expected, rel=0.15)


def _ref(kind, foot, t0, duration, step):
    phase = types.SimpleNamespace(kind=kind, t0=t0, duration=duration, step=step)
    return types.SimpleNamespace(phase=phase, swing_foot=foot if kind == "swing" else None)


def test_push_starts_at_mid_swing_towards_the_lifted_foot(sim):
    sim.reset(sim.state()[0])
    sim.data.xfrc_applied[:] = 0
    push = Push(200.0, direction="towards_foot", foot="rh_foot", phase=0.5, duration=0.05, swing_index=1)
    push.setup(sim)
    dt = sim.timestep
    # rh_foot swings twice: [1.0, 1.5) (step 2) and [3.0, 3.5) (step 6); lh_foot in between
    plan = [(0.0, "dwell", None, 0, 1, -1), (1.0, "swing", "rh_foot", 1.0, 0.5, 2),
            (1.5, "load", None, 1.5, 0.1, 2), (2.0, "swing", "lh_foot", 2.0, 0.5, 3),
            (3.0, "swing", "rh_foot", 3.0, 0.5, 6), (3.5, "load", None, 3.5, 0.1, 6)]
    forces = []
    for tick in range(4000):
        t = tick * dt
        row = [p for p in plan if p[0] <= t + 1e-12][-1]
        push.apply(sim, t, _ref(row[1], row[2], row[3], row[4], row[5]))
        forces.append(sim.data.xfrc_applied[sim.base_body, :3].copy())
    forces = np.array(forces)
    on = np.nonzero(np.linalg.norm(forces, axis=1) > 0)[0]
    assert on[0] == 3250 and len(on) == 50  # mid-swing of the second swing, 0.05 s
    rec = push.record()
    assert rec["start_tick"] == 3250 and rec["impulse"] == pytest.approx(10.0)
    # rh_foot is on the right (−y at heading 0): the push is sideways towards it
    assert np.allclose(forces[on[0]], [0.0, -200.0, 0.0], atol=1e-6)


def test_push_errors():
    with pytest.raises(ValueError, match="exactly one trigger"):
        Push(10.0, direction="left")
    with pytest.raises(ValueError, match="needs a foot"):
        Push(10.0, direction="towards_foot", time=1.0)
    with pytest.raises(ValueError, match="direction"):
        Push(10.0, direction="sideways", time=1.0)


def test_step_terrain_raises_the_ground_ahead():
    from wbid.campaign.scenarios import front_foot_x
    from wbid.robots import load_config

    config = load_config("hyq")
    step = StepTerrain(front_foot_x(config) + 0.05, 0.04)
    sim = step.make_sim(config)
    step.setup(sim)
    assert step.record()["boxes"] >= 1
    # a ray down at x0 + 0.1 hits the raised top, one behind the feet hits z = 0
    geomid = np.zeros(1, dtype=np.int32)
    for x, z in ((step.x0 + 0.1, 0.04), (0.0, 0.0)):
        d = mujoco.mj_ray(sim.model, sim.data, np.array([x, 0.3, 1.0]), np.array([0, 0, -1.0]),
                          None, 1, -1, geomid)
        assert 1.0 - d == pytest.approx(z, abs=1e-9)
    with pytest.raises(ValueError, match="not split"):
        StepTerrain(5.0, 0.04).setup(sim)


@pytest.mark.parametrize("angle, direction, uphill", [
    (10.0, "forward", (1.0, 0.0)), (20.0, "left", (0.0, 1.0)), (15.0, 135.0, (-0.5**0.5, 0.5**0.5)),
    (-10.0, "right", (0.0, -1.0)),  # negative: descending to the right
])
def test_slope_tilts_gravity_downhill(angle, direction, uphill):
    from wbid.sim import MujocoSim

    sim = MujocoSim("hyq")  # its own: the slope changes the model's gravity
    slope = Slope(angle, direction)
    slope.setup(sim)
    g = np.array(sim.model.opt.gravity)
    assert np.linalg.norm(g) == pytest.approx(9.81, abs=1e-12)
    assert math.degrees(math.acos(-g[2] / 9.81)) == pytest.approx(abs(angle), abs=1e-9)
    # the horizontal part points down the slope: −uphill, of size |g| sin(angle)
    u = np.array([*uphill, 0.0])
    assert np.allclose(g[:2], -9.81 * math.sin(math.radians(angle)) * u[:2], atol=1e-9)
    rec = slope.record()
    assert rec["type"] == "slope" and rec["applied"] and np.allclose(rec["gravity"], g)
    assert np.allclose(rec["uphill"], u, atol=1e-12)


def test_slope_errors():
    for angle in (45.0, -50.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="slope angle"):
            Slope(angle)
    for direction in ("up", "towards_foot", float("nan"), True, (1.0, 0.0)):
        with pytest.raises(ValueError, match="slope direction"):
            Slope(10.0, direction)
    assert Slope(10.0).record()["applied"] is False
