"""CompliantContact motion rows against finite differences of the contact point p(q)
(fd_helpers: steps and tolerances). The header's rows J q̈ + F f = rhs: rows 0-1 the rigid
tangential motion t_i·(J q̈ + J̇ q̇) = 0 (t_1, t_2 ⟂ n, orthonormal); row 2 the force law at the
horizon T, n·f = K ε_T + D (ε_T − ε) / T with ε_T = ε + T ε̇ + T² ε̈ and ε̈ = −n·(J q̈ + J̇ q̇)
(ε, ε̇ the propagated penetration and rate), checked at random q̈ with J and J̇ q̇ from the FD."""

import numpy as np
import pytest

import wbid
import fd_helpers as fd

FRAMES = {"hyq": "lh_foot", "talos": "left_sole_link"}
K, D, DT = 2.0e4, 2.0e3, 1e-3
NORMAL = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])  # a slope


@pytest.mark.parametrize("horizon", [DT, 0.02])
@pytest.mark.parametrize("name", FRAMES)
def test_rows_against_finite_differences(name, horizon):
    r = fd.load(name)
    fid = r.frame(FRAMES[name])
    contact = wbid.CompliantContact(r.robot, FRAMES[name], K, D, dt=DT, normal=NORMAL)
    contact.horizon = horizon
    T = horizon
    eps, eps_rate = 0.004, 0.01
    contact.set_penetration(eps, eps_rate)
    state = wbid.RobotState(r.robot)
    p = fd.point_function(r, fid, np.zeros(3))
    rng = np.random.default_rng(71)
    for q, v in fd.random_states(r, seed=71):
        state.update(q, v)
        contact.compute(state)
        J, rhs = np.asarray(contact.motion_jacobian), np.asarray(contact.motion_rhs)
        F = np.asarray(contact.motion_force_matrix)
        J3, drift = fd.jacobian_fd(p, r, q), fd.drift_fd(p, r, q, v)
        # Tangential rows: t_i^T of the rigid rows, t_1, t_2 orthonormal and normal to n.
        tangents = J[:2] @ np.linalg.pinv(J3)
        fd.check(J[:2], tangents @ J3, fd.JAC_RTOL, f"{name} tangential rows in the span of J")
        np.testing.assert_allclose(tangents @ tangents.T, np.eye(2), atol=1e-7)
        np.testing.assert_allclose(tangents @ NORMAL, 0, atol=1e-7)
        fd.check(rhs[:2], -tangents @ drift, fd.DRIFT_RTOL, f"{name} tangential drift")
        assert not F[:2].any()
        np.testing.assert_allclose(F[2], NORMAL, atol=1e-15)
        np.testing.assert_allclose(contact.normal, NORMAL, atol=1e-15)
        # Normal row: the force law at random q̈ (and q̈ = 0).
        for qdd in [np.zeros(r.nv)] + list(rng.normal(0, 2, (2, r.nv))):
            fn_rows = rhs[2] - J[2] @ qdd  # n·f from the row
            eps_ddot = -NORMAL @ (J3 @ qdd + drift)
            eps_T = eps + T * eps_rate + T**2 * eps_ddot
            fn_law = K * eps_T + D * (eps_T - eps) / T
            assert fn_rows == pytest.approx(fn_law, rel=fd.DRIFT_RTOL), (name, T, qdd[:3])
        # J̇ q̇ moves n·f by more than the tolerance: a dropped drift would be caught.
        assert (K * T**2 + D * T) * abs(NORMAL @ drift) > 100 * fd.DRIFT_RTOL * abs(rhs[2])
