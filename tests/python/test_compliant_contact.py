"""Compliant contacts (f_n = K eps + D eps_dot, eps propagated) against hand-derived solutions."""

import numpy as np
import pytest

import wbid

M, H = 10.0, 0.1  # body mass (kg), foot offset below the CoM (m)
BLOCK = f"""<robot name="block">
  <link name="body"><inertial><origin xyz="0 0 0"/><mass value="{M}"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="foot"/>
  <joint name="foot_joint" type="fixed"><parent link="body"/><child link="foot"/>
    <origin xyz="0 0 -{H}"/></joint>
</robot>"""
K, D, DT = 1.0e4, 200.0, 1e-3
G = 9.81


def _block(formulation="reduced"):
    robot = wbid.RobotModel.from_urdf_string(BLOCK, wbid.BaseType.FreeFlyer)
    s = wbid.ControllerSettings()
    s.formulation = wbid.FormulationType.Full if formulation == "full" else wbid.FormulationType.Reduced
    ctrl = wbid.Controller(robot, s)
    contact = wbid.CompliantContact(robot, "foot", K, D, dt=DT)
    ctrl.add_contact(contact)
    return robot, ctrl, contact


@pytest.mark.parametrize("formulation", ["full", "reduced"])
def test_single_body_on_spring_damper_matches_hand_derivation(formulation):
    robot, ctrl, contact = _block(formulation)
    assert robot.na == 0
    eps1, rate = 0.01, 0.2
    contact.set_penetration(eps1, rate)
    eps2 = eps1 - DT * rate
    q = np.array([0.0, 0.0, H - eps1, 0, 0, 0, 1])
    sol = ctrl.step(q, np.zeros(6))
    assert sol.ok, sol.message
    # m z'' = f - m g,  f = (K + D/dt)(2 eps1 - eps2 - dt^2 z'') - (D/dt) eps1.
    c = K + D / DT
    zdd = (c * (2 * eps1 - eps2) - D / DT * eps1 - M * G) / (M + c * DT**2)
    f = c * (2 * eps1 - eps2 - DT**2 * zdd) - D / DT * eps1
    assert sol.qdd[2] == pytest.approx(zdd, abs=1e-9)
    np.testing.assert_allclose(sol.qdd[[0, 1, 3, 4, 5]], 0, atol=1e-9)
    np.testing.assert_allclose(ctrl.contact_force("foot"), [0, 0, f], atol=1e-9 * f)
    # The penetration advances with the solution's acceleration.
    assert contact.penetration == pytest.approx(2 * eps1 - eps2 - DT**2 * zdd, abs=1e-15)
    # and the force is the model's: K eps + D eps_dot.
    assert f == pytest.approx(contact.model_force(contact.penetration, contact.penetration_rate), rel=1e-12)


@pytest.mark.parametrize("formulation", ["full", "reduced"])
def test_preview_horizon_matches_hand_derivation(formulation):
    """With horizon T the law is imposed at t + T, the foot's acceleration held over T:
    f = K (eps + T eps_dot + T^2 eps_ddot) + D (eps_dot + T eps_ddot), eps_ddot = -z''. The
    propagation stays one tick (advance uses dt)."""
    eps1, rate = 0.01, 0.2
    q = np.array([0.0, 0.0, H - eps1, 0, 0, 0, 1])
    sols = {}
    for T in (None, DT, 0.02):
        _, ctrl, contact = _block(formulation)
        if T is not None:
            contact.horizon = T
        assert contact.horizon == (DT if T is None else T)
        contact.set_penetration(eps1, rate)
        sol = ctrl.step(q, np.zeros(6))
        assert sol.ok, sol.message
        sols[T] = (sol.qdd.copy(), ctrl.contact_force("foot").copy())
        T = contact.horizon
        # m z'' = f - m g  =>  (m + K T^2 + D T) z'' = K (eps + T eps_dot) + D eps_dot - m g.
        zdd = (K * (eps1 + T * rate) + D * rate - M * G) / (M + K * T**2 + D * T)
        f = K * (eps1 + T * rate - T**2 * zdd) + D * (rate - T * zdd)
        assert f == pytest.approx(M * (zdd + G), rel=1e-12)
        assert sol.qdd[2] == pytest.approx(zdd, abs=1e-9)
        np.testing.assert_allclose(sol.qdd[[0, 1, 3, 4, 5]], 0, atol=1e-9)
        np.testing.assert_allclose(ctrl.contact_force("foot"), [0, 0, f], atol=1e-9 * f)
        assert contact.penetration == pytest.approx(eps1 + DT * rate - DT**2 * zdd, abs=1e-15)
    # T = dt is the one-tick model (the row of the test above), bit for bit the default.
    c = K + D / DT
    assert sols[DT][0][2] == pytest.approx((c * (eps1 + DT * rate) - D / DT * eps1 - M * G) / (M + c * DT**2),
                                           abs=1e-9)
    for a, b in zip(sols[None], sols[DT]):
        np.testing.assert_array_equal(a, b)


def test_preview_horizon_must_cover_one_tick():
    _, _, contact = _block()
    for T in (0.5 * DT, 0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError):
            contact.horizon = T
    assert contact.horizon == DT


def test_drop_on_soft_ground_settles_at_static_deflection():
    """Integrating the body with the scheme the contact assumes (position Verlet), the propagated
    penetration equals the true one and settles at m g / K."""
    robot, ctrl, contact = _block()
    z_prev = z = H  # foot touching the surface, at rest
    pens = []
    for k in range(3000):
        zd = (z - z_prev) / DT
        sol = ctrl.step(np.array([0, 0, z, 0, 0, 0, 1.0]), np.array([0, 0, zd, 0, 0, 0]))
        assert sol.ok, sol.message
        z_prev, z = z, 2 * z - z_prev + DT**2 * sol.qdd[2]
        assert contact.penetration == pytest.approx(H - z, abs=1e-12)
        pens.append(contact.penetration)
    assert min(pens) >= -1e-12  # never pulls the ground (eps >= 0)
    assert pens[-1] == pytest.approx(M * G / K, rel=1e-3)
    assert ctrl.contact_force("foot")[2] == pytest.approx(M * G, rel=1e-3)


def test_compliant_and_rigid_contacts_mix_in_both_formulations():
    robot = wbid.load_robot("hyq")
    q = robot.reference_configuration("standing")
    out = []
    for formulation in (wbid.FormulationType.Full, wbid.FormulationType.Reduced):
        s = wbid.ControllerSettings()
        s.formulation = formulation
        ctrl = wbid.Controller(robot, s)
        com = wbid.CoMTask(kp=100.0, kd=20.0)
        posture = wbid.PostureTask(robot, weight=1e-2, kp=10.0, kd=6.0)
        posture.set_reference_from_configuration(q)
        ctrl.add_task(com)
        ctrl.add_task(posture)
        for foot in ("lf_foot", "rh_foot"):
            ctrl.add_contact(wbid.PointContact(robot, foot))
        for foot in ("lh_foot", "rf_foot"):
            c = wbid.CompliantContact(robot, foot, 2e4, 400.0)
            c.set_penetration(0.01)
            ctrl.add_contact(c)
        ctrl.update(q, np.zeros(robot.nv))
        com.set_reference(ctrl.state.com)
        sol = ctrl.step(q, np.zeros(robot.nv))
        assert sol.ok, sol.message
        out.append((sol.qdd, sol.tau, sol.f))
        # The compliant feet carry K eps_k + D eps_dot_k.
        for foot in ("lh_foot", "rf_foot"):
            c = ctrl.contact(foot)
            assert ctrl.contact_force(foot)[2] == pytest.approx(
                c.model_force(c.penetration, c.penetration_rate), rel=1e-9)
    for a, b in zip(*out):
        assert np.linalg.norm(a - b) <= 1e-8 * (1 + np.linalg.norm(b))
