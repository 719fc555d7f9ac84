"""MomentumTask and RobotState's centroidal quantities against Pinocchio's own centroidal
algorithms (ccrba, computeCentroidalMomentumTimeVariation), and the task's rows in a solve."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
from wbid import problems
from wbid_helpers import pin_model, random_hyq_state


@pytest.mark.parametrize("name", ["talos", "hyq"])
def test_centroidal_quantities_are_pinocchios(name):
    rng = np.random.default_rng(7)
    if name == "talos":
        robot, ctrl, q0, _ = problems.talos_standing("reduced")
    else:
        robot, ctrl, q0, _ = problems.hyq_standing("reduced")
    model = pin_model(name)
    data = model.createData()
    for _ in range(3):
        q, v = random_hyq_state(robot, rng, q0)
        ctrl.update(q, v)
        st = ctrl.state
        Ag = pin.ccrba(model, data, q, v)  # about the CoM, world axes (Pinocchio's [linear; angular])
        np.testing.assert_allclose(st.centroidal_map, Ag, atol=1e-10 * np.abs(Ag).max())
        np.testing.assert_allclose(st.centroidal_momentum, data.hg.vector, atol=1e-10)
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, np.zeros(model.nv))
        np.testing.assert_allclose(st.centroidal_drift, data.dhg.vector, atol=1e-9)


def test_momentum_task_rows_give_the_commanded_rate():
    """Talos standing, the angular-momentum damping task alone at a high weight: the solved q̈
    gives ḣ_ang = −Kd h_ang (Pinocchio's momentum rate at the solved q̈), while the masked linear
    rows leave the CoM to its own task."""
    rng = np.random.default_rng(1)
    robot, ctrl, q0, _ = problems.talos_standing("reduced")
    kd = 5.0
    task = wbid.MomentumTask(weight=1e3, kd=kd, mask=[0, 0, 0, 1, 1, 1])
    ctrl.add_task(task)
    q, v = random_hyq_state(robot, rng, q0, joint_spread=0.05, vel_spread=0.2)
    sol = ctrl.step(q, v)
    assert sol.ok
    model = pin_model("talos")
    data = model.createData()
    pin.computeCentroidalMomentumTimeVariation(model, data, q, v, np.asarray(sol.qdd))
    h_ang, dh_ang = data.hg.vector[3:], data.dhg.vector[3:]
    np.testing.assert_allclose(dh_ang, -kd * h_ang, atol=1e-3 * max(1.0, np.abs(kd * h_ang).max()))
    np.testing.assert_allclose(task.error[3:], -h_ang, atol=1e-10)
    with pytest.raises(ValueError, match="finite"):
        task.set_reference(np.full(6, np.nan))
