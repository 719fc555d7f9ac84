"""Tasks written in Python (wbid.PythonTask, wbid.Task subclasses) against the C++ tasks they
re-implement: the same rows (the C++ CoMTask, BandTask), the same solutions in both formulations
and at a strict priority level, the finite-difference drift against the analytic one, and clear
errors for a task that misbehaves."""

import numpy as np
import pytest

import wbid
from wbid import problems
from wbid_helpers import random_hyq_state


class PythonCoM(wbid.PythonTask):
    """The CoM task in Python: e = c − c_ref, J = J_com; J̇ q̇ by finite differences unless
    ``analytic``."""

    def __init__(self, robot, target, kp, kd, analytic=False, **kw):
        super().__init__(robot, "python_com", 3, kp=kp, kd=kd, **kw)
        self.target, self.analytic = np.asarray(target, float), analytic

    def error(self, state):
        return state.com - self.target

    def jacobian(self, state):
        return state.com_jacobian

    def drift(self, state):
        return state.com_drift if self.analytic else super().drift(state)


class TrunkHeight(wbid.PythonTask):
    """The trunk frame's height kept above h_min (an inequality task)."""

    def __init__(self, robot, h_min, **kw):
        super().__init__(robot, "trunk_height", 1, lower=h_min, **kw)
        self.frame = robot.frame_id("trunk")

    def error(self, state):
        return state.frame_position(self.frame)[2:]

    def jacobian(self, state):
        return state.frame_jacobian(self.frame)[2:3]


def moving_hyq(formulation="reduced", seed=0):
    robot, ctrl, q, com = problems.hyq_standing(formulation, "eiquadprog")
    q, v = random_hyq_state(robot, np.random.default_rng(seed), q, joint_spread=0.1, vel_spread=0.5)
    ctrl.update(q, v)
    return robot, ctrl, q, v, com


@pytest.mark.parametrize("analytic, tol", [(True, 1e-12), (False, 1e-7)])
def test_python_com_task_has_the_rows_of_the_cpp_one(analytic, tol):
    robot, ctrl, q, v, com = moving_hyq()
    target = ctrl.state.com + np.array([0.02, -0.01, 0.03])
    com.set_reference(target)
    mine = PythonCoM(robot, target, kp=100.0, kd=20.0, analytic=analytic)
    ref, got = com.compute_rows(ctrl), mine.compute_rows(ctrl)
    np.testing.assert_array_equal(got.A_qdd, ref.A_qdd)
    assert np.linalg.norm(ctrl.state.com_drift) > 1e-2  # the state moves: the drift matters
    np.testing.assert_allclose(got.b, ref.b, rtol=0, atol=tol * (1 + np.abs(ref.b).max()))


@pytest.mark.parametrize("formulation", ["reduced", "full"])
def test_a_controller_with_the_python_task_solves_as_with_the_cpp_one(formulation):
    robot, ctrl, q, v, com = moving_hyq(formulation)
    target = ctrl.state.com + np.array([0.0, 0.03, 0.0])
    com.set_reference(target)
    reference = ctrl.step(q, v)
    ctrl.remove_task("com")
    ctrl.add_task(PythonCoM(robot, target, kp=100.0, kd=20.0, analytic=True))
    sol = ctrl.step(q, v)
    assert reference.ok and sol.ok
    np.testing.assert_allclose(sol.tau, reference.tau, atol=1e-8 * np.abs(reference.tau).max())
    np.testing.assert_allclose(sol.qdd, reference.qdd, atol=1e-8 * (1 + np.abs(reference.qdd).max()))


def test_finite_difference_drift_matches_the_frame_drift():
    robot, ctrl, q, v, _ = moving_hyq(seed=3)
    task = TrunkHeight(robot, 0.5)
    exact = ctrl.state.frame_drift(task.frame)[2]
    assert abs(exact) > 1e-2
    assert task.drift(ctrl.state)[0] == pytest.approx(exact, rel=1e-6)


def test_trunk_height_band_holds_at_a_strict_level():
    """A CoM reference 10 cm down pulls the trunk down; the band (priority 0) stops it at the
    horizon, the other tasks (priority 1) do what is left."""
    robot, ctrl, q, com = problems.hyq_standing("reduced", "auto")
    v = np.zeros(robot.nv)
    for name in ("com", "trunk", "posture"):
        ctrl.task(name).priority = 1
    com.set_reference(ctrl.state.com - np.array([0.0, 0.0, 0.10]))
    free = ctrl.step(q, v)
    height = ctrl.state.frame_position(robot.frame_id("trunk"))[2]
    band = TrunkHeight(robot, height - 1e-3)
    ctrl.add_task(band, priority=0)
    sol = ctrl.step(q, v)
    assert free.ok and sol.ok and ctrl.hierarchical
    rows = band.compute_rows(ctrl)
    lo = rows.lower[0]
    assert rows.A_qdd[0] @ free.qdd < lo - 1.0  # without the band the trunk goes below h_min
    assert rows.A_qdd[0] @ sol.qdd >= lo - 1e-8 * (1 + abs(lo))
    assert sol.levels[0].violation < 1e-8


def test_a_raw_task_subclass_fills_the_rows_of_a_band_task():
    robot, ctrl, q, v, _ = moving_hyq()
    A = np.random.default_rng(2).standard_normal((2, robot.nv))
    ref = wbid.BandTask(robot, "band", A, np.array([-1.0, -np.inf]), np.array([1.0, 2.0]))

    class RawBand(wbid.Task):
        def __init__(self):
            super().__init__("raw_band", 2, 1.0, inequality=True)

        def compute(self, state, contacts, rows):
            rows.resize(2, state.robot.nv, 0, 0)
            rows.A_qdd, rows.lower, rows.upper = A, ref.lower, ref.upper

    mine = RawBand()
    got, want = mine.compute_rows(ctrl), ref.compute_rows(ctrl)
    assert mine.is_inequality and mine.dim == 2
    for k in ("A_qdd", "lower", "upper"):
        np.testing.assert_array_equal(getattr(got, k), getattr(want, k))


def test_a_failing_python_task_raises_and_the_controller_recovers():
    robot, ctrl, q, v, _ = moving_hyq()

    class Broken(wbid.Task):
        def __init__(self, mode):
            super().__init__("broken", 1)
            self.mode = mode

        def compute(self, state, contacts, rows):
            if self.mode == "raise":
                raise ValueError("no height today")
            rows.resize(2, state.robot.nv, 0, 0)  # two rows for a task of dim 1

    ctrl.add_task(Broken("raise"))
    with pytest.raises(ValueError, match="no height today"):
        ctrl.step(q, v)
    ctrl.remove_task("broken")
    ctrl.add_task(Broken("rows"))
    with pytest.raises(RuntimeError, match="'broken' filled 2 rows, its dim is 1"):
        ctrl.step(q, v)
    ctrl.remove_task("broken")
    assert ctrl.step(q, v).ok


def test_python_task_errors_are_clear():
    robot = wbid.load_robot("hyq")
    with pytest.raises(ValueError, match="kp must be finite"):
        PythonCoM(robot, np.zeros(3), kp=-1.0, kd=1.0)
    with pytest.raises(ValueError, match="lower <= upper"):
        TrunkHeight(robot, 0.5, upper=0.4)

    class WrongShape(PythonCoM):
        def jacobian(self, state):
            return state.com_jacobian[:2]

    _, ctrl, q, v, _ = moving_hyq()
    with pytest.raises(ValueError, match=r"jacobian \(2, 18\), expected \(3,\) and \(3, 18\)"):
        WrongShape(robot, np.zeros(3), 1.0, 1.0).compute_rows(ctrl)
    with pytest.raises(ValueError, match="sizes must be >= 0"):
        wbid.LinearRows().resize(-1, robot.nv, 0, 0)
    rows = wbid.LinearRows()
    rows.resize(2, robot.nv, 0, 0)
    with pytest.raises(ValueError, match="has 3 rows, the rows were sized for 2"):
        rows.A_qdd = np.zeros((3, robot.nv))
    with pytest.raises(TypeError, match="has no compute"):  # a bare wbid.Task
        wbid.Task("bare", 1).compute_rows(ctrl)


@pytest.mark.parametrize("band", [True, False])
def test_custom_task_example_keeps_the_trunk_up(band):
    """examples/custom_task.py --quick: the final trunk height recomputed by Pinocchio from the
    printed q; with the band it stays within 2 mm of h_min (the horizon's overshoot), without it
    the CoM task takes the trunk more than 1 cm below."""
    import pathlib
    import subprocess
    import sys

    import pinocchio as pin
    from wbid_helpers import pin_model

    example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "custom_task.py"
    out = subprocess.run([sys.executable, str(example), "--quick"] + ([] if band else ["--no-band"]),
                         check=True, capture_output=True, text=True).stdout
    vals = dict(line.split(" = ", 1) for line in out.splitlines() if " = " in line)
    q = np.array(vals["q"].split(), float)
    model = pin_model("hyq")
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    z = data.oMf[model.getFrameId("trunk")].translation[2]
    assert z == pytest.approx(float(vals["trunk_z_final"]), abs=1e-8)
    h_min = float(vals["h_min"])
    if band:
        assert float(vals["trunk_z_lowest"]) >= h_min - 2e-3 and z >= h_min - 2e-3
    else:
        assert z < h_min - 1e-2


class HardTrunkHeight(wbid.PythonConstraint):
    """TrunkHeight as a hard constraint."""

    def __init__(self, robot, h_min):
        super().__init__(robot, "hard_trunk_height", 1, lower=h_min)
        self.frame = robot.frame_id("trunk")

    error, jacobian = TrunkHeight.error, TrunkHeight.jacobian


@pytest.mark.parametrize("formulation", ["reduced", "full"])
def test_python_constraint_is_hard_in_the_weighted_problem(formulation):
    robot, ctrl, q, com = problems.hyq_standing(formulation, "eiquadprog")
    v = np.zeros(robot.nv)
    com.set_reference(ctrl.state.com - np.array([0.0, 0.0, 0.10]))
    free = ctrl.step(q, v)
    height = ctrl.state.frame_position(robot.frame_id("trunk"))[2]
    hard = HardTrunkHeight(robot, height - 1e-3)
    ctrl.add_constraint(hard)
    sol = ctrl.step(q, v)
    assert free.ok and sol.ok and not ctrl.hierarchical
    rows = hard.compute_rows(ctrl)
    lo = rows.lower[0]
    assert rows.A_qdd[0] @ free.qdd < lo - 1.0
    assert rows.A_qdd[0] @ sol.qdd == pytest.approx(lo, abs=1e-8 * (1 + abs(lo)))  # active, met


def test_a_bare_constraint_has_no_compute():
    _, ctrl, q, v, _ = moving_hyq()
    ctrl.add_constraint(wbid.Constraint("bare"))
    with pytest.raises(TypeError, match="constraint 'bare' has no compute"):
        ctrl.step(q, v)


def test_constraint_rows_of_another_robot_are_refused():
    """compute_rows of a controller's joint limits on another robot's controller: an error, not
    an out-of-bounds read of that robot's state."""
    _, hyq, q, v, _ = moving_hyq()
    ur5 = wbid.Controller(wbid.load_robot("ur5"))
    ur5.update(wbid.load_robot("ur5").neutral_configuration(), np.zeros(6))
    with pytest.raises(ValueError, match="joint limits 'joint_limits' were built for a robot with 12"):
        hyq.joint_limits.compute_rows(ur5)
    assert hyq.joint_limits.compute_rows(hyq).rows == 12
