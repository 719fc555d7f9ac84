"""CoMRegionTask, an inequality task: its rows must mean A (c + dt ċ + dt² c̈ / 2)_xy <= b with c,
ċ = J_c v and c̈ = J_c q̈ + J̇_c v from Pinocchio's Python bindings (the independent reference);
and in a hierarchy it keeps HyQ's CoM inside its support triangle while a lower level pulls the
CoM out of it."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
import fd_helpers as fd
from wbid import problems

DT = 0.1
A = np.array([[1.0, 0.0], [-1.0, 0.5], [0.2, -1.0]])  # three half-planes, not axis-aligned only
B = np.array([0.05, 0.1, 0.03])


@pytest.mark.parametrize("name", ["hyq", "talos"])
def test_rows_are_the_region_at_the_horizon(name):
    r = fd.load(name)
    task = wbid.CoMRegionTask("region", A, B, dt=DT)
    assert task.is_inequality and task.dim == 3
    ctrl = r.controller(task)
    h = 0.5 * DT**2
    for q, v in fd.random_states(r, seed=43):
        rows = fd.rows_at(ctrl, task, q, v)
        J = pin.jacobianCenterOfMass(r.model, r.data, q)
        pin.centerOfMass(r.model, r.data, q, v, np.zeros(r.nv))  # c, ċ and c̈ at q̈ = 0 (J̇ v)
        c, dc, drift = r.data.com[0], r.data.vcom[0], r.data.acom[0]
        fd.check(fd.dense_qdd(rows, r.nv), h * A @ J[:2], 1e-9, f"{name} region A")
        fd.check(rows.upper, B - A @ (c + DT * dc + h * drift)[:2], 1e-9, f"{name} region upper")
        assert np.all(rows.lower == -np.inf)


def test_region_errors():
    with pytest.raises(ValueError, match="columns"):
        wbid.CoMRegionTask("region", np.ones((2, 3)), np.ones(2))
    with pytest.raises(ValueError, match="bounds"):
        wbid.CoMRegionTask("region", np.ones((2, 2)), np.ones(3))
    with pytest.raises(ValueError, match="finite"):
        wbid.CoMRegionTask("region", np.ones((1, 2)), np.array([np.nan]))
    with pytest.raises(ValueError, match="dt"):
        wbid.CoMRegionTask("region", np.ones((1, 2)), np.ones(1), dt=0.0)


def _triangle(points, margin):
    """Half-planes (A, b) of the triangle of three xy points, shrunk by `margin` (m)."""
    rows, offsets = [], []
    centre = points.mean(axis=0)
    for i in range(3):
        p, s = points[i], points[(i + 1) % 3]
        normal = np.array([s[1] - p[1], p[0] - s[0]])
        normal /= np.linalg.norm(normal)
        if normal @ (centre - p) > 0:
            normal = -normal  # outward
        rows.append(normal)
        offsets.append(normal @ p - margin)
    return np.array(rows), np.array(offsets)


@pytest.mark.parametrize("with_region", [True, False])
def test_region_keeps_the_com_over_the_support(with_region):
    """HyQ on three feet, its CoM reference 10 cm towards the lifted foot (level 1, the posture
    last): outside the support triangle. The triangle shrunk by 3 cm as a region at level 0. 1 s
    on the model's own dynamics: with the region, every tick solved and the CoM never more than
    1 mm out of the region (measured 0.31 mm); without it the CoM crosses the triangle's edge and
    HyQ falls (the hard constraints become infeasible; the CoM 0.6 m out of the region)."""
    robot, ctrl, q, com = problems.hyq_standing("reduced", "auto", n_feet=3)
    feet = np.array([ctrl.state.frame_position(robot.frame_id(f))[:2] for f in problems.HYQ_FEET[:3]])
    Ar, br = _triangle(feet, 0.03)
    swing = wbid.FrameTask(robot, problems.HYQ_FEET[3], name="swing", type=wbid.FrameTaskType.Position,
                           kp=100.0, kd=20.0)
    swing.set_reference(ctrl.state.frame_position(robot.frame_id(problems.HYQ_FEET[3])))
    ctrl.add_task(swing, priority=1)
    ctrl.task("trunk").priority = 1
    ctrl.task("posture").priority = 2
    com.priority = 1
    lifted = ctrl.state.frame_position(robot.frame_id(problems.HYQ_FEET[3]))[:2]
    outside = ctrl.state.com.copy()  # 10 cm towards the lifted foot: across the diagonal
    outside[:2] += 0.1 * (lifted - outside[:2]) / np.linalg.norm(lifted - outside[:2])
    assert (Ar @ outside[:2] - br).max() > 0.09
    com.set_reference(outside)
    if with_region:
        ctrl.add_task(wbid.CoMRegionTask("region", Ar, br, dt=0.1), priority=0)
    v = np.zeros(robot.nv)
    worst = -np.inf
    for _ in range(1000):
        sol = ctrl.step(q, v)
        if not sol.ok:
            break
        v = v + 1e-3 * sol.qdd
        q = robot.integrate(q, 1e-3 * v)
        worst = max(worst, (Ar @ ctrl.state.com[:2] - br).max())
    if with_region:
        assert sol.ok, sol.message
        assert worst < 1e-3
    else:
        assert worst > 0.03 and not sol.ok
