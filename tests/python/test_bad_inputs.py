"""Bad input never crashes wbid and never comes back as a silent answer.

Each case runs in its own process (bad_input_runner.py), so a segfault fails that case, not the
run: all of them forked, one by one, from one runner that has imported wbid and loaded the robots
(``--batch``; a fresh interpreter per case cost ≈ 45 s), the harness itself checked against a
fresh runner below. Expected: a clear exception naming the problem, or a failed Solution (ok
False, status and message set, zero outputs).
"""

import json
import os
import pathlib
import subprocess
import sys

import pytest

RUNNER = pathlib.Path(__file__).with_name("bad_input_runner.py")

# (id, code, expected start of the runner's line)
CASES = [
    # state vectors and quaternions
    ("q-short", "standing().step(q[:5], v)", "RAISED ValueError: wbid: configuration q has size 5"),
    ("q-long", "standing().step(np.r_[q, 0.0], v)", "RAISED ValueError: wbid: configuration q has size 20"),
    ("v-short", "standing().step(q, v[:3])", "RAISED ValueError: wbid: velocity v has size 3"),
    ("q-nan", "x = q.copy(); x[9] = np.nan; standing().step(x, v)", "RAISED ValueError: wbid: configuration q has non-finite"),
    ("v-inf", "x = v.copy(); x[0] = np.inf; standing().step(q, x)", "RAISED ValueError: wbid: velocity v has non-finite"),
    ("quat-zero", "x = q.copy(); x[3:7] = 0; standing().step(x, v)", "RAISED ValueError: wbid: the base quaternion q[3:7] is zero"),
    ("quat-unnormalised", "x = q.copy(); x[3:7] *= 2; standing().step(x, v)", "RAISED ValueError: wbid: the base quaternion q[3:7] has norm 2"),
    ("q-2d", "standing().step(q[None, :], v)", "RAISED TypeError"),
    ("q-strings", "standing().step(np.array(['a'] * 19), v)", "RAISED TypeError"),
    # frame indices and names
    ("frame-index-negative", "c = standing(); c.update(q, v); c.state.frame_position(-1)", "RAISED IndexError: wbid: frame index -1 out of range"),
    ("frame-index-end", "c = standing(); c.update(q, v); c.state.frame_rotation(len(robot.frame_names()))", "RAISED IndexError: wbid: frame index"),
    ("frame-velocity-huge", "c = standing(); c.update(q, v); c.state.frame_velocity(10**6)", "RAISED IndexError"),
    ("frame-drift-huge", "c = standing(); c.update(q, v); c.state.frame_drift(2**31 - 1)", "RAISED IndexError"),
    ("frame-jacobian", "c = standing(); c.update(q, v); c.state.frame_jacobian(-5)", "RAISED IndexError"),
    ("frame-unknown", "wbid.FrameTask(robot, 'nosuch')", "RAISED ValueError: wbid: unknown frame 'nosuch'"),
    ("contact-frame-unknown", "wbid.PointContact(robot, 'nosuch')", "RAISED ValueError: wbid: unknown frame 'nosuch'"),
    ("joint-unknown", "wbid.PostureTask(robot, joints=['nosuch'])", "RAISED ValueError: wbid: unknown actuated joint 'nosuch'"),
    ("joint-twice", "wbid.PostureTask(robot, joints=['lf_haa_joint', 'lf_haa_joint'])", "RAISED ValueError: wbid: PostureTask 'posture': joint 'lf_haa_joint' is selected twice"),
    ("task-unknown", "standing().task('nosuch')", "RAISED ValueError: wbid: no task named 'nosuch'"),
    ("contact-unknown", "standing().contact('nosuch')", "RAISED ValueError: wbid: no active contact named 'nosuch'"),
    ("remove-unknown", "standing().remove_contact('nosuch')", "RAISED ValueError: wbid: no active contact named 'nosuch'"),
    ("solver-unknown", "standing(solver='nosuch')", "RAISED ValueError: wbid: unknown QP solver 'nosuch'"),
    ("solver-proxqp", "standing(solver='proxqp')", "RAISED ValueError: wbid: unknown QP solver 'proxqp' (the ProxQP backend was removed"),
    ("reference-unknown", "robot.reference_configuration('nosuch')", "RAISED ValueError: wbid: unknown reference configuration 'nosuch'; available: standing"),
    # objects of another robot, sizes
    ("posture-of-arm", "c = standing(); c.add_task(wbid.PostureTask(arm, name='arm'))", "RAISED ValueError: wbid: task 'arm' was built for the robot 'ur5'"),
    ("frame-task-of-arm", "c = standing(); c.add_task(wbid.FrameTask(arm, 'tool0'))", "RAISED ValueError: wbid: task 'tool0' was built for the robot 'ur5'"),
    ("contact-of-arm", "c = wbid.Controller(arm); c.add_contact(wbid.PointContact(robot, 'lf_foot'))", "RAISED ValueError: wbid: contact 'lf_foot' was built for the robot 'hyq'"),
    ("torque-task-small", "standing().add_task(wbid.TorqueTask(3))", "RAISED ValueError: wbid: torque task 'torque' has 3 rows, but the robot 'hyq'"),
    ("torque-task-large", "standing().add_task(wbid.TorqueTask(40))", "RAISED ValueError: wbid: torque task 'torque' has 40 rows"),
    ("torque-task-negative", "wbid.TorqueTask(-1)", "RAISED ValueError: wbid: TorqueTask's na must be >= 0"),
    ("torque-reference-size", "t = wbid.TorqueTask(robot.na); t.set_reference(np.zeros(3))", "RAISED ValueError: wbid: torque reference has size 3"),
    ("same-robot-twice", "c = standing(); c.add_task(wbid.FrameTask(wbid.load_robot('hyq'), 'trunk', name='trunk_again')); c.step(q, v)", "OK"),
    # gains, weights, references
    ("kp-negative", "wbid.CoMTask(kp=-1.0)", "RAISED ValueError: wbid: kp must be finite and >= 0"),
    ("kd-nan", "wbid.CoMTask(kd=float('nan'))", "RAISED ValueError: wbid: kd must be finite and >= 0"),
    ("kp-wrong-size", "wbid.PostureTask(robot, kp=np.ones(3))", "RAISED ValueError: wbid: kp has size 3, expected 12"),
    ("kp-wrong-type", "wbid.CoMTask(kp=[[1.0, 2.0]])", "RAISED TypeError: wbid: task 'com': kp must be a float or a 1-D array of 3 floats"),
    ("mask-values", "t = wbid.CoMTask(); t.mask = np.array([1.0, 0.5, 1.0])", "RAISED ValueError: wbid: a task mask holds 0 or 1"),
    ("weight-negative", "wbid.CoMTask(weight=-1.0)", "RAISED ValueError: wbid: task 'com': the weight must be finite and >= 0"),
    ("task-name-empty", "wbid.CoMTask(name='')", "RAISED ValueError: wbid: a task needs a name"),
    ("task-twice", "c = standing(); c.add_task(wbid.CoMTask())", "RAISED ValueError: wbid: a task named 'com' exists already"),
    ("com-reference-nan", "wbid.CoMTask().set_reference(np.array([0.0, np.nan, 0.0]))", "RAISED ValueError: wbid: CoM reference position is not finite"),
    ("frame-rotation-bad", "wbid.FrameTask(robot, 'trunk').set_reference(np.zeros(3), np.ones((3, 3)))", "RAISED ValueError: wbid: frame reference rotation is not a rotation matrix"),
    ("frame-velocity-size", "wbid.FrameTask(robot, 'trunk').set_reference(np.zeros(3), np.eye(3), np.zeros(3))", "RAISED TypeError: wbid: velocity must be 6 floats"),
    ("posture-reference-size", "wbid.PostureTask(robot).set_reference(np.zeros(3))", "RAISED ValueError: wbid: posture reference q has size 3"),
    ("posture-configuration-short", "wbid.PostureTask(robot).set_reference_from_configuration(q[:4])", "RAISED ValueError: wbid: the configuration has size 4"),
    ("relaxation-weight-nan", "s = wbid.RelaxationSettings(); s.contact_weight = float('nan'); standing(relaxation=s)", "RAISED ValueError: wbid: relaxation weights and damping must be finite and >= 0"),
    ("friction-margin-negative", "standing(friction_margin=-1.0)", "RAISED ValueError: wbid: task 'friction_margin': the weight must be finite and >= 0"),
    ("force-regularization-negative", "standing(force_regularization=-1.0)", "RAISED ValueError: wbid: task 'force_regularization': the weight must be finite and >= 0"),
    ("force-matrix-nan", "standing().force_regularization.set_matrix(np.full((3, 3), np.nan))", "RAISED ValueError: wbid: the force weighting matrix must be finite"),
    ("force-matrix-indefinite", "standing().force_regularization.set_matrix(-np.eye(3))", "RAISED ValueError: wbid: the force weighting matrix must be positive semi-definite"),
    # contacts
    ("mu-negative", "wbid.PointContact(robot, 'lf_foot', mu=-0.5)", "RAISED ValueError: wbid: the friction coefficient must be in (0, 1000]"),
    ("mu-huge", "wbid.PointContact(robot, 'lf_haa_joint', mu=2.85e16)", "RAISED ValueError: wbid: the friction coefficient must be in (0, 1000]"),
    ("gain-huge", "c = standing(); c.task('com').kp = 1e200; c.task('com').set_reference(np.array([1.0, 0.0, 0.6])); c.step(q, v)", "FAILED NumericalError"),
    ("cone-facets", "c = wbid.PointContact(robot, 'lf_foot'); c.friction_cone = wbid.FrictionCone(0.5, 4); cone = c.friction_cone; cone.facets = 10**9; c.friction_cone = cone", "RAISED ValueError: wbid: a friction pyramid needs 4 to 64 facets"),
    ("normal-zero", "wbid.PointContact(robot, 'lf_foot', normal=np.zeros(3))", "RAISED ValueError: wbid: the contact normal must be a non-zero vector"),
    ("force-bounds-crossed", "wbid.PointContact(robot, 'lf_foot').set_normal_force_bounds(10.0, 1.0)", "RAISED ValueError: wbid: contact 'lf_foot': normal force bounds"),
    ("drift-gains-negative", "wbid.PointContact(robot, 'lf_foot').set_drift_gains(-1.0, 0.0)", "RAISED ValueError: wbid: contact 'lf_foot': drift gains must be finite and >= 0"),
    ("contact-reference-nan", "wbid.PointContact(robot, 'lf_foot').set_reference(np.full(3, np.nan))", "RAISED ValueError: wbid: contact 'lf_foot': the reference position is not finite"),
    ("contact-twice", "standing().add_contact(wbid.PointContact(robot, 'lf_foot'))", "RAISED ValueError: wbid: a contact named 'lf_foot' is already active"),
    ("surface-collinear", "wbid.SurfaceContact(robot, 'lf_foot', [np.zeros(3), np.array([0.1, 0, 0]), np.array([0.2, 0, 0])])", "RAISED ValueError: wbid: surface contact points are collinear"),
    ("surface-two-points", "wbid.SurfaceContact(robot, 'lf_foot', [np.zeros(3), np.array([0.1, 0, 0])])", "RAISED ValueError: wbid: a surface contact needs >= 3 points"),
    ("surface-size-negative", "wbid.SurfaceContact(robot, 'lf_foot', -0.1, 0.1)", "RAISED ValueError: wbid: a surface contact needs length > 0"),
    ("compliant-stiffness", "wbid.CompliantContact(robot, 'lf_foot', -1.0, 0.0)", "RAISED ValueError: wbid: compliant contact 'lf_foot' needs K > 0 and D >= 0"),
    ("compliant-dt", "wbid.CompliantContact(robot, 'lf_foot', 1e4, 10.0, dt=0.0)", "RAISED ValueError: wbid: a compliant contact needs a finite dt > 0"),
    ("force-task-unknown-contact", "standing().add_task(wbid.ContactForceTask('nosuch'))", "RAISED ValueError: wbid: contact force task 'force:nosuch': no active contact named 'nosuch'"),
    ("force-task-removed-contact", "c = standing(); c.remove_contact('lf_foot'); c.add_task(wbid.ContactForceTask('lf_foot'))", "RAISED ValueError: wbid: contact force task 'force:lf_foot': no active contact"),
    ("force-task-wrong-dim", "standing().add_task(wbid.ContactForceTask('lf_foot', 6))", "RAISED ValueError: wbid: contact force task 'force:lf_foot' has 6 rows"),
    ("force-task-dim", "wbid.ContactForceTask('lf_foot', 4)", "RAISED ValueError: wbid: a contact force has 3 or 6 entries"),
    # limits
    ("joint-limits-nan", "standing().joint_limits.set_velocity_limit(np.full(12, np.nan))", "RAISED ValueError: wbid: velocity limits must be >= 0"),
    ("joint-position-nan", "standing().joint_limits.set_position_limits(np.full(12, np.nan), np.ones(12))", "RAISED ValueError: wbid: position limits need q_min <= q_max"),
    ("joint-limits-dt", "standing(joint_limits=wbid.JointLimitSettings(velocity=True, dt=-1.0))", "RAISED ValueError: wbid: the joint-limit horizon dt must be finite and > 0"),
    ("torque-limits-nan", "standing().torque_limits.set_limits(np.full(12, np.nan), np.ones(12))", "RAISED ValueError: wbid: torque limits need tau_min <= tau_max"),
    ("torque-limits-size", "standing().torque_limits.set_limits(np.zeros(3), np.ones(3))", "RAISED ValueError: wbid: tau_min has size 3, expected 12"),
    # infeasible problems: a failed Solution with zero outputs
    ("infeasible-forces", "c = standing(); [c.contact(f).set_normal_force_bounds(1e5, 2e5) for f in FEET]; c.step(q, v)", "COMMAND Relaxed"),
    ("infeasible-joint-limits", "c = standing(joint_limits=wbid.JointLimitSettings(acceleration=True, velocity=True)); c.joint_limits.set_acceleration_limit(np.zeros(12)); x = v.copy(); x[6:] = 50.0; c.step(q, x)", "COMMAND Relaxed"),
    ("infeasible-forces-no-relaxation", "s = wbid.RelaxationSettings(); s.enabled = False; c = standing(relaxation=s); [c.contact(f).set_normal_force_bounds(1e5, 2e5) for f in FEET]; c.step(q, v)", "FAILED Infeasible"),
    ("infeasible-joint-limits-no-relaxation", "s = wbid.RelaxationSettings(); s.enabled = False; c = standing(relaxation=s, joint_limits=wbid.JointLimitSettings(acceleration=True, velocity=True)); c.joint_limits.set_acceleration_limit(np.zeros(12)); x = v.copy(); x[6:] = 50.0; c.step(q, x)", "FAILED Infeasible"),
    ("reference-nan-in-qp", "c = standing(); t = wbid.CoMTask(name='far', kp=1e308); c.add_task(t); t.set_reference(np.array([1e308, 0.0, 0.0])); c.step(q, v)", "FAILED NumericalError"),
    # misuse of the call order, lifetimes
    ("solve-before-update", "wbid.Controller(robot).solve()", "RAISED RuntimeError: wbid: call update(q, v) (or step) before solve()"),
    ("qp-before-step", "wbid.Controller(robot).qp", "RAISED RuntimeError: wbid: no QP built yet"),
    ("state-outlives-controller", "s = standing().state; s.com", "OK"),
    ("solution-outlives-controller", "c = standing(); sol = c.step(q, v); del c; import gc; gc.collect(); sol", "OK"),
    ("views-are-copies", "t = wbid.CoMTask(kp=1.0); k = t.kp; k[0] = -5.0; c = standing(); c.settings.solver = 'zzz'; c.contact('lf_foot').friction_cone.facets = 10**6; c.state.com[0] = 1.0; sol = c.step(q, v); assert t.kp[0] == 1.0 and c.settings.solver != 'zzz' and c.contact('lf_foot').friction_cone.facets == 4; sol", "OK"),
    ("solution-kept-over-ticks", "c = standing(); a = c.step(q, v); tau = a.tau.copy(); c.formulation = wbid.FormulationType.Full; junk = [np.ones(1000) for _ in range(100)]; b = c.step(q, 0.1 * np.ones(18)); assert np.array_equal(a.tau, tau); a", "OK"),
    ("qp-inconsistent", "p = wbid.QpProblem(); p.H = np.eye(3); p.g = np.zeros(2); wbid.make_solver('eiquadprog').solve(p)", "RAISED ValueError: wbid: inconsistent QP sizes"),
    ("qp-inconsistent-daqp", "p = wbid.QpProblem(); p.H = np.eye(2); p.g = np.zeros(2); p.C = np.ones((1, 2)); p.l = np.zeros(1); wbid.make_solver('daqp').solve(p)", "RAISED ValueError: wbid: inconsistent QP sizes: l and u"),
    # models and files
    ("urdf-missing", "wbid.load_robot('/missing.urdf')", "RAISED FileNotFoundError: URDF file not found: '/missing.urdf'"),
    ("robot-unknown", "wbid.load_robot('nosuch')", "RAISED ValueError: unknown robot 'nosuch'"),
    ("srdf-of-another-robot", "import wbid.loading as L; wbid.load_robot('ur5', srdf=str(L.robots_dir() / 'hyq_description/srdf/hyq.srdf'))", "RAISED ValueError: wbid: the SRDF"),
    ("srdf-missing", "wbid.load_robot('hyq', srdf='/missing.srdf')", "RAISED FileNotFoundError: SRDF file not found"),
    ("urdf-text-junk", "wbid.RobotModel.from_urdf_string('<robot')", "RAISED ValueError: wbid: cannot parse the URDF"),
    ("urdf-massless", "wbid.RobotModel.from_urdf_string('<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><limit effort=\"1\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint></robot>')", "RAISED ValueError: wbid: the model has no mass"),
]


SEGFAULT = "import ctypes; ctypes.string_at(0)"


def run_case(code: str) -> subprocess.CompletedProcess:
    """One case in a fresh runner process."""
    return subprocess.run([sys.executable, str(RUNNER), code], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ))


@pytest.fixture(scope="module")
def batch():
    """Every case (and a segfault) through ``bad_input_runner.py --batch``: code -> the case
    process's {returncode, stdout, stderr}."""
    codes = [c[1] for c in CASES] + [SEGFAULT]
    proc = subprocess.run([sys.executable, str(RUNNER), "--batch"], input=json.dumps(codes), capture_output=True,
                          text=True, timeout=120 * len(codes), env=dict(os.environ))
    assert proc.returncode == 0, f"the batch runner failed ({proc.returncode}): {proc.stderr[-2000:]}"
    results = json.loads(proc.stdout)
    assert len(results) == len(codes)
    return dict(zip(codes, results))


@pytest.mark.parametrize("code, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(batch, code, expected):
    proc = batch[code]
    assert proc["returncode"] == 0, f"crashed (return code {proc['returncode']}): {proc['stderr'][-2000:]}"
    line = proc["stdout"].strip().splitlines()[-1]
    assert line.startswith(expected), line


def test_runner_reports_a_crash(batch):
    """The harness itself: a segfault in a case is seen as a non-zero return code, by a fresh
    runner and by the batch's forked case process (which leaves the other cases alone)."""
    assert run_case(SEGFAULT).returncode != 0
    assert batch[SEGFAULT]["returncode"] != 0


@pytest.mark.parametrize("case", ["q-short", "solution-kept-over-ticks", "infeasible-forces"])
def test_batch_case_reports_what_a_fresh_runner_does(batch, case):
    """The forked case process answers as a fresh runner process does."""
    code = next(c[1] for c in CASES if c[0] == case)
    fresh = run_case(code)
    assert (batch[code]["returncode"], batch[code]["stdout"]) == (fresh.returncode, fresh.stdout)
