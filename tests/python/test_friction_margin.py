"""The friction margin (FrictionMarginTask) against a brute-force reference, and the force
regularisation's dimensionless scale against its closed form.

Reference (friction_reference): for the net contact wrench of wbid's solution, the smallest
largest tangential-to-normal ratio any force distribution reaches (|f_x|, |f_y| <= ρ f_n per foot
— the 4-sided pyramid, the measure used here for both).
"""

from __future__ import annotations

import numpy as np
import pytest
from friction_reference import min_friction, net_wrench_rows
from wbid import problems
from wbid.problems import HYQ_FEET


def ratio(f: np.ndarray) -> float:
    """Largest max(|f_x|, |f_y|) / f_n over the feet (world z normal)."""
    f = f.reshape(-1, 3)
    return float(np.max(np.maximum(np.abs(f[:, 0]), np.abs(f[:, 1])) / np.maximum(f[:, 2], 1e-9)))


def unloading_case(margin: float, formulation="reduced", steps=5):
    """HyQ on four feet, one being unloaded (at most 20 N), with a sideways and forward CoM
    acceleration that needs tangential forces. Returns (controller, forces, foot positions, fmax)."""
    robot, ctrl, q, com = problems.hyq_standing(formulation, "eiquadprog", 4, mu=1.0, friction_margin=margin)
    fmax = np.array([1e4, 1e4, 1e4, 20.0])
    ctrl.contact(HYQ_FEET[3]).set_normal_force_bounds(0.0, fmax[3])
    c0 = np.array(ctrl.state.com)
    com.set_reference(c0, np.zeros(3), np.array([0.8, -1.2, 0.0]))
    v = np.zeros(robot.nv)
    for _ in range(steps):  # the shares come from the last solution: a few ticks at one state
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
    feet = np.array([ctrl.state.frame_position(robot.frame_id(f)) for f in HYQ_FEET])
    return ctrl, np.array(sol.f), feet, fmax


def test_margin_uses_at_most_1_5_times_the_friction_the_motion_needs():
    ctrl, f, feet, fmax = unloading_case(margin=1.0)
    wrench = net_wrench_rows(feet) @ f
    need = min_friction(feet, wrench, fmax)
    assert need > 0.05  # the motion does need friction
    assert ratio(f) <= 1.5 * need, (ratio(f), need)
    # Without the margin the light foot spends much more of its cone (the test can fail).
    _, f_plain, _, _ = unloading_case(margin=0.0)
    assert ratio(f_plain) > 2.0 * need, (ratio(f_plain), need)


def test_margin_biases_no_task_and_is_exact_in_both_formulations():
    full = unloading_case(1.0, "full")
    reduced = unloading_case(1.0, "reduced")
    np.testing.assert_allclose(full[1], reduced[1], atol=1e-6 * np.abs(reduced[1]).max())
    # The net force (what the tasks ask for) is that of the problem without the margin.
    _, f_plain, _, _ = unloading_case(0.0)
    net = lambda f: f.reshape(-1, 3).sum(axis=0)  # noqa: E731
    np.testing.assert_allclose(net(reduced[1]), net(f_plain), atol=0.02 * np.abs(net(f_plain)).max())


def test_shares_follow_the_normal_forces():
    ctrl, f, _, _ = unloading_case(margin=1.0)
    shares = np.array(ctrl.friction_margin.shares)
    fn = f.reshape(-1, 3)[:, 2]
    np.testing.assert_allclose(shares, fn / fn.sum(), atol=1e-3)


@pytest.mark.parametrize("w", [1e-8, 1e-6, 1e-4, 1e-2, 1e-1])
def test_force_regularization_is_dimensionless(w):
    """Holding the CoM still on four feet, w ‖f / (m g)‖² lowers the CoM's vertical acceleration by
    at most w / (n g) (closed form for an even split and the CoM task alone, see
    ForceRegularization): small at every w, no collapse."""
    robot, ctrl, q, com = problems.hyq_standing("reduced", "eiquadprog", 4, force_regularization=w)
    sol = ctrl.step(q, np.zeros(robot.nv))
    assert sol.ok, sol.message
    az = float(np.sum(sol.f.reshape(-1, 3)[:, 2]) / robot.mass - 9.81)  # vertical CoM acceleration
    bias = w / (4 * 9.81)  # with the CoM task alone; the posture task resists it too
    assert -1.3 * bias - 1e-7 <= az <= 1e-7, (az, bias)
    if w >= 1e-4:  # the scale is the one stated: the bias is there, proportional to w
        assert az <= -0.2 * bias, (az, bias)
