"""Per-step time of the controller on the reference problems (figures, not a test).

    python benchmarks/bench_step.py [--steps 5000] [--json benchmarks/results.json]

HyQ standing: 4 point contacts, CoM + trunk orientation + posture tasks, torque limits, friction.
Talos standing: two 6D soles (4 corner forces each), CoM + posture, torque limits.
Each problem runs in both formulations and with each QP backend; the state follows a slow CoM
sway so the QP changes every step. `step` is the C++ time measured inside Controller.step
(model update + QP build + solve); `python` is the wall time of the Python call.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

import wbid
from wbid import problems

def hyq(formulation, solver):
    return problems.hyq_standing(formulation, solver)


def talos(formulation, solver):
    return problems.talos_standing(formulation, solver)


def run(make, formulation, solver, steps):
    robot, ctrl, q, com = make(formulation, solver)
    v = np.zeros(robot.nv)
    ctrl.update(q, v)
    c0 = ctrl.state.com.copy()
    step_us, python_us, solve_us, failures = [], [], [], 0
    for k in range(steps + 200):
        t = 1e-3 * k
        com.set_reference(c0 + np.array([0.0, 0.02 * np.sin(2 * np.pi * 0.5 * t), 0.0]))
        qk = q.copy()
        qk[7:] += 1e-3 * np.sin(2 * np.pi * 0.5 * t)  # a slowly changing state
        t0 = time.perf_counter()
        sol = ctrl.step(qk, v)
        t1 = time.perf_counter()
        if k < 200:
            continue  # warm-up
        failures += not sol.ok
        step_us.append(sol.timings.total)
        solve_us.append(sol.timings.solve)
        python_us.append(1e6 * (t1 - t0))
    qp = ctrl.qp
    return {
        "variables": int(qp.g.size), "equalities": int(qp.b.size), "inequalities": int(qp.l.size),
        "step_median_us": float(np.median(step_us)), "step_p99_us": float(np.percentile(step_us, 99)),
        "solve_median_us": float(np.median(solve_us)),
        "python_median_us": float(np.median(python_us)), "python_p99_us": float(np.percentile(python_us, 99)),
        "failures": failures, "steps": steps,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results.json"))
    args = parser.parse_args()
    rows = []
    print(f"{'problem':8} {'formulation':11} {'solver':10} {'n/eq/in':>10} {'median':>8} {'p99':>8} "
          f"{'solve':>8} {'python':>8}  (µs)")
    for name, make in (("hyq", hyq), ("talos", talos)):
        for formulation in ("reduced", "full"):
            for solver in wbid.available_solvers():
                r = run(make, formulation, solver, args.steps)
                r.update(problem=name, formulation=formulation, solver=solver)
                rows.append(r)
                dims = f"{r['variables']}/{r['equalities']}/{r['inequalities']}"
                print(f"{name:8} {formulation:11} {solver:10} {dims:>10} {r['step_median_us']:8.1f} "
                      f"{r['step_p99_us']:8.1f} {r['solve_median_us']:8.1f} {r['python_median_us']:8.1f}"
                      + (f"  {r['failures']} failures" if r["failures"] else ""))
    with open(args.json, "w") as f:
        json.dump({"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
                   "load": os.getloadavg(), "results": rows}, f, indent=1)
    print(f"written {args.json}")


if __name__ == "__main__":
    main()
