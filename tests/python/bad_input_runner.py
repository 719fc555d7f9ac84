"""Runs one bad-input case in this process and prints what happened (see test_bad_inputs.py).

    python bad_input_runner.py CODE

CODE runs with ``wbid``, ``np``, ``robot`` (HyQ), ``arm`` (UR5), ``q``, ``v``, ``FEET`` and
``standing()`` (``wbid.problems.hyq_standing``'s controller: CoM, trunk and posture tasks, four
foot contacts) in scope; the
value of its last expression is the result. Prints one line: ``RAISED <type>: <message>``,
``FAILED <status>`` (a Solution with ok False whose outputs are all zero and whose message is set),
``COMMAND <status>`` (the relaxed problem's or the damping mode's finite command, with a message),
``BAD-SOLUTION <why>`` (a failed Solution with non-zero or NaN outputs, or an ok one with NaN), or
``OK``. A crash shows as the process's return code.

    python bad_input_runner.py --batch < cases.json

runs each CODE of a JSON list in its own process too, forked from this one once the set-up above
is done (what a fresh runner does before the case), and prints a JSON list of
``{"returncode", "stdout", "stderr"}``, one per case, as ``subprocess.run`` would give them
(a signal: minus its number; a case gets 120 s). The forks spare each case the ≈ 0.5 s of
interpreter start and imports.
"""

import ast
import sys

import numpy as np

import wbid
from wbid import problems

FEET = problems.HYQ_FEET
robot = wbid.load_robot("hyq")
arm = wbid.load_robot("ur5")
q = robot.reference_configuration("standing")
v = np.zeros(robot.nv)


def standing(**settings):
    """The HyQ reference problem's controller, with these ControllerSettings fields."""
    return problems.hyq_standing(**settings)[1]


def describe(result) -> str:
    if not isinstance(result, wbid.Solution):
        return "OK"
    outputs = np.concatenate([result.tau, result.qdd, result.f])
    if result.ok:
        return "OK" if np.all(np.isfinite(outputs)) else "BAD-SOLUTION non-finite outputs with ok"
    if result.has_command:  # relaxed problem or damping mode: a command, said so
        if not result.message or not np.all(np.isfinite(outputs)):
            return "BAD-SOLUTION a command without a message or with non-finite outputs"
        return f"COMMAND {result.status.name}"
    if not result.message or result.status == wbid.SolveStatus.Solved:
        return "BAD-SOLUTION failed without a status and message"
    if np.any(outputs != 0):
        return "BAD-SOLUTION failed with non-zero outputs"
    return f"FAILED {result.status.name}"


def run(code: str) -> str:
    tree = ast.parse(code)
    last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    scope = dict(globals())
    try:
        exec(compile(tree, "<case>", "exec"), scope)
        result = eval(compile(ast.Expression(last.value), "<case>", "eval"), scope) if last else None
    except Exception as e:  # noqa: BLE001 - reported to the test
        return f"RAISED {type(e).__name__}: {e}".replace("\n", " ")
    return describe(result)


def _forked(code: str, timeout: int = 120) -> dict:
    """Run one case in a child process forked from this one (stdout / stderr to files)."""
    import os
    import tempfile
    import traceback

    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: the case, then exit without running the parent's clean-up
            status = 1
            try:
                os.dup2(out.fileno(), 1)
                os.dup2(err.fileno(), 2)
                import signal

                signal.alarm(timeout)  # a hung case dies of SIGALRM
                print(run(code))
                status = 0
            except BaseException:  # noqa: BLE001 - as an uncaught exception of a fresh runner
                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(status)
        _, wait_status = os.waitpid(pid, 0)
        returncode = os.waitstatus_to_exitcode(wait_status)
        texts = []
        for f in (out, err):
            f.seek(0)
            texts.append(f.read().decode(errors="replace"))
    return {"returncode": returncode, "stdout": texts[0], "stderr": texts[1]}


if __name__ == "__main__":
    if sys.argv[1:] == ["--batch"]:
        import json

        results = [_forked(code) for code in json.load(sys.stdin)]
        sys.stdout.write(json.dumps(results))
    else:
        print(run(sys.argv[1]))
