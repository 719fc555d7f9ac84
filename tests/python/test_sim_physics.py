"""Physical behaviour of the MuJoCo bridge: standing under PD + contact-consistent feed-forward,
contact forces (sign, frame, total), soft ground stiffness, patches, non-foot contact detection."""

import numpy as np
import pytest
from sim_helpers import standing_feedforward

from wbid.robots import reference_configuration
from wbid.sim import GroundParams, GroundPatch, MujocoSim
from wbid.sim.ground import ground_cells

G = 9.81
HYQ_MASS = 86.774


def _stand(sim, duration, kp=300.0, kd=10.0):
    """Run PD (gains scaled by mass relative to HyQ) + feed-forward at the reference posture.
    Returns (z0, min z, max z, any non-foot ground contact)."""
    q0 = reference_configuration(sim.config, sim.pin_model)
    sim.reset(q0)
    tau_ff, _ = standing_feedforward(sim.pin_model, q0, sim.foot_frames)
    s = sim.total_mass / HYQ_MASS
    z0 = sim.base_height()
    zs, bad = [], False
    for _ in range(int(round(duration / sim.timestep))):
        q, v = sim.state()
        sim.step(tau_ff + s * kp * (q0[7:] - q[7:]) - s * kd * v[6:])
        zs.append(sim.base_height())
        bad |= sim.non_foot_ground_contact()
    return z0, min(zs), max(zs), bad


@pytest.mark.parametrize("robot", ["hyq", "solo12", "go2"])
def test_sim_stands_for_one_second(robot):
    sim = MujocoSim(robot)
    z0, zmin, zmax, bad = _stand(sim, 1.0)
    assert abs(sim.time - 1.0) < 1e-9
    assert z0 - zmin < 0.01 and zmax - z0 < 0.01, (z0, zmin, zmax)
    assert not bad, "a non-foot geom touched the ground"
    contacts = sim.foot_contacts()
    assert all(c for c, _ in contacts.values())
    fz = sum(f[2] for _, f in contacts.values())
    assert fz == pytest.approx(sim.total_mass * G, rel=0.02)
    for _, f in contacts.values():  # ground pushes up, friction small
        assert f[2] > 0 and np.linalg.norm(f[:2]) < sim.config.friction * f[2]


def test_sim_hyq_contact_forces_match_the_design():
    sim = MujocoSim("hyq")
    _stand(sim, 1.0)
    q0 = reference_configuration(sim.config, sim.pin_model)
    _, f_design = standing_feedforward(sim.pin_model, q0, sim.foot_frames)
    f_meas = np.array([f for _, f in sim.foot_contacts().values()])
    np.testing.assert_allclose(f_meas[:, 2], f_design.reshape(-1, 3)[:, 2], rtol=0.02)


def test_sim_soft_ground_penetration_matches_stiffness():
    k = 2e4
    sim = MujocoSim("hyq", ground=GroundParams(stiffness=k, damping=1e3))
    assert 0.3 < sim.diag_a < 0.7  # notes: ≈ 0.50 kg⁻¹ for HyQ feet
    _, _, _, bad = _stand(sim, 1.5)
    assert not bad
    r = sim.config.foot_radius
    pos, contacts = sim.foot_positions(), sim.foot_contacts()
    for foot in sim.foot_frames:
        pen = r - pos[foot][2]
        assert pen == pytest.approx(contacts[foot][1][2] / k, rel=0.03), foot


def test_sim_soft_patch_under_front_feet_only():
    k = 2e4
    patch = GroundPatch((0.0, 2.0), (-1.0, 1.0), GroundParams(stiffness=k, damping=1e3))
    sim = MujocoSim("hyq", patches=[patch])
    _stand(sim, 1.5)
    r = sim.config.foot_radius
    pos, contacts = sim.foot_positions(), sim.foot_contacts()
    for foot in ("lf_foot", "rf_foot"):
        assert r - pos[foot][2] == pytest.approx(contacts[foot][1][2] / k, rel=0.03)
    for foot in ("lh_foot", "rh_foot"):
        assert 0.0 < r - pos[foot][2] < 0.004  # rigid floor (K_eq ~ 1e5 N/m)
    assert sum(f[2] for _, f in contacts.values()) == pytest.approx(sim.total_mass * G, rel=0.02)


def test_sim_ground_cells_cover_the_square_once():
    patches = [GroundPatch((0.0, 1.0), (-0.5, 0.5)), GroundPatch((0.5, 2.0), (0.0, 1.0))]
    cells = ground_cells(patches, None, extent=10.0)
    area = sum(4 * c.half_size[0] * c.half_size[1] for c in cells)
    assert area == pytest.approx(400.0)
    inside = [c for c in cells if c.patch_index == 0]
    assert sum(4 * c.half_size[0] * c.half_size[1] for c in inside) == pytest.approx(1.0)
    assert any(c.patch_index == 1 for c in cells)


def test_sim_detects_trunk_on_the_ground():
    sim = MujocoSim("hyq")
    q = reference_configuration(sim.config, sim.pin_model)
    q[2] = 0.05  # trunk mesh reaches 0.10 m below the base origin
    sim.reset(q)
    assert sim.non_foot_ground_contact()
    q[2] = 0.8  # in the air: nothing touches
    sim.reset(q)
    assert not sim.non_foot_ground_contact()
    assert not any(c for c, _ in sim.foot_contacts().values())
