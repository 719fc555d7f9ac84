"""Random sequences of wbid API calls with random arguments (hypothesis), run by test_fuzz_api.py
in a subprocess so that a crash fails the test instead of killing pytest.

Every call must either work or raise ValueError, IndexError or TypeError; every Solution must be
ok with finite outputs, or failed with a status, a message and zero outputs.

    python fuzz_runner.py N_EXAMPLES
"""

import faulthandler
import sys

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wbid

FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
ROBOT = wbid.load_robot("hyq")
Q0 = ROBOT.reference_configuration("standing")
NAMES = FEET + ["trunk", "nosuch", "", "lf_haa_joint"]
ALLOWED = (ValueError, IndexError, TypeError)

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-10.0, 10.0),
    st.sampled_from([0.0, -1.0, 1e-300, 1e300, float("nan"), float("inf")]),
)
ints = st.one_of(st.integers(-3, 45), st.sampled_from([-(2**31), 2**31 - 1, 10**6]))
sizes = st.sampled_from([0, 1, 3, 4, 6, 12, 18, 19, 20])


def vectors(size=None):
    n = sizes if size is None else st.just(size)
    return n.flatmap(lambda k: st.lists(floats, min_size=k, max_size=k).map(np.array))


def perturbed(base):
    """`base` with a few entries replaced by arbitrary floats (mostly a valid state)."""
    return st.lists(st.tuples(st.integers(0, len(base) - 1), floats), max_size=2).map(
        lambda changes: _apply(base, changes))


def _apply(base, changes):
    x = np.array(base, dtype=float)
    for i, val in changes:
        x[i] = val
    return x


ops = st.one_of(
    st.tuples(st.just("step"), perturbed(Q0), perturbed(np.zeros(ROBOT.nv))),
    st.tuples(st.just("step_raw"), vectors(), vectors()),
    st.tuples(st.just("com_reference"), vectors()),
    st.tuples(st.just("kp"), st.one_of(floats, vectors())),
    st.tuples(st.just("mask"), vectors()),
    st.tuples(st.just("torque_task"), ints),
    st.tuples(st.just("frame"), ints),
    st.tuples(st.just("force_bounds"), st.sampled_from(FEET), floats, floats),
    st.tuples(st.just("remove_contact"), st.sampled_from(NAMES)),
    st.tuples(st.just("add_contact"), st.sampled_from(NAMES), floats),
    st.tuples(st.just("posture"), st.lists(st.sampled_from(ROBOT.actuated_joint_names + ["nosuch"]), max_size=4)),
    st.tuples(st.just("force_task"), st.sampled_from(NAMES), st.sampled_from([3, 6, 0, -1])),
    st.tuples(st.just("limits"), st.booleans(), st.booleans(), st.booleans(), floats),
    st.tuples(st.just("velocity_limit"), vectors()),
    st.tuples(st.just("weight"), floats),
    st.tuples(st.just("solver"), st.sampled_from(wbid.available_solvers() + ["nosuch"])),
)


def check(sol):
    out = np.concatenate([sol.tau, sol.qdd, sol.f])
    if sol.ok or sol.has_command:  # solved, or the relaxed problem's / damping mode's command
        assert np.all(np.isfinite(out)), "a command with non-finite outputs"
        assert sol.ok or sol.message, "a relaxed command without a message"
    else:
        assert sol.message and sol.status != wbid.SolveStatus.Solved, "failed without a status"
        assert np.all(out == 0), "failed with non-zero outputs"


def apply(ctrl, com, op):
    kind, *args = op
    if kind == "step":
        check(ctrl.step(*args))
    elif kind == "step_raw":
        check(ctrl.step(*args))
    elif kind == "com_reference":
        com.set_reference(args[0])
    elif kind == "kp":
        com.kp = args[0]
    elif kind == "mask":
        com.mask = args[0]
    elif kind == "torque_task":
        ctrl.add_task(wbid.TorqueTask(args[0], name=f"torque{len(ctrl.task_names)}"))
    elif kind == "frame":
        ctrl.update(Q0, np.zeros(ROBOT.nv))
        ctrl.state.frame_position(args[0])
    elif kind == "force_bounds":
        if ctrl.has_contact(args[0]):
            ctrl.contact(args[0]).set_normal_force_bounds(args[1], args[2])
    elif kind == "remove_contact":
        ctrl.remove_contact(args[0])
    elif kind == "add_contact":
        ctrl.add_contact(wbid.PointContact(ROBOT, args[0], mu=args[1]))
    elif kind == "posture":
        ctrl.add_task(wbid.PostureTask(ROBOT, name=f"posture{len(ctrl.task_names)}", joints=args[0]))
    elif kind == "force_task":
        ctrl.add_task(wbid.ContactForceTask(args[0], args[1], name=f"force{len(ctrl.task_names)}"))
    elif kind == "limits":
        ctrl.joint_limits.settings = wbid.JointLimitSettings(*args)
    elif kind == "velocity_limit":
        ctrl.joint_limits.set_velocity_limit(args[0])
    elif kind == "weight":
        com.weight = args[0]
    elif kind == "solver":
        ctrl.solver = args[0]


def make_controller():
    ctrl = wbid.Controller(ROBOT)
    com = wbid.CoMTask(kp=100.0, kd=20.0)
    ctrl.add_task(com)
    for f in FEET:
        ctrl.add_contact(wbid.PointContact(ROBOT, f))
    return ctrl, com


def main(n_examples: int) -> None:
    @settings(max_examples=n_examples, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.lists(ops, min_size=1, max_size=12))
    def sequence(calls):
        # A call that never returns is a bug too (eiquadprog looped on a 1e16 friction cone):
        # 60 s for one sequence of at most 13 steps, then a traceback and a failed run.
        faulthandler.dump_traceback_later(60, exit=True)
        ctrl, com = make_controller()
        for op in calls:
            try:
                apply(ctrl, com, op)
            except ALLOWED:
                pass
        check(ctrl.step(Q0, np.zeros(ROBOT.nv)))  # still usable after the misuse

    sequence()
    faulthandler.cancel_dump_traceback_later()
    print(f"FUZZ OK {n_examples}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
