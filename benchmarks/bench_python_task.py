"""Cost of a task written in Python per control tick (figures, not a test).

    OMP_NUM_THREADS=1 python benchmarks/bench_python_task.py [--steps 3000] [--json benchmarks/python_task.json]

HyQ standing (problems.hyq_standing, reduced, auto), its CoM task in C++ (wbid.CoMTask), or the
same task in Python (wbid.PythonTask: error and Jacobian from the state) with the analytic drift
(state.com_drift) or the default finite-difference drift (two extra model updates). The three
controllers step in turn, tick by tick, on the same slowly moving state; the figure is the wall
time of the Python call ctrl.step(q, v) (the Python task runs inside it).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import time

import numpy as np

import wbid
from wbid import problems


class PythonCoM(wbid.PythonTask):
    def __init__(self, robot, target, analytic):
        super().__init__(robot, "com", 3, kp=100.0, kd=20.0)
        self.target, self.analytic = target, analytic

    def error(self, state):
        return state.com - self.target

    def jacobian(self, state):
        return state.com_jacobian

    def drift(self, state):
        return state.com_drift if self.analytic else super().drift(state)


def controller(kind):
    robot, ctrl, q, com = problems.hyq_standing("reduced", "auto")
    if kind != "C++ CoMTask":
        ctrl.remove_task("com")
        ctrl.add_task(PythonCoM(robot, ctrl.state.com.copy(), analytic=kind.endswith("analytic drift")))
    return robot, ctrl, q


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    kinds = ["C++ CoMTask", "PythonTask, analytic drift", "PythonTask, finite-difference drift"]
    setups = [controller(k) for k in kinds]
    times = {k: [] for k in kinds}
    for i in range(args.steps + 200):
        for kind, (robot, ctrl, q0) in zip(kinds, setups):
            q = q0.copy()
            q[7:] += 1e-3 * np.sin(2 * np.pi * 0.5e-3 * i)
            v = np.zeros(robot.nv)
            v[6:] = 1e-3 * np.pi * np.cos(2 * np.pi * 0.5e-3 * i)
            t0 = time.perf_counter()
            sol = ctrl.step(q, v)
            t1 = time.perf_counter()
            assert sol.ok, sol.message
            if i >= 200:
                times[kind].append(1e6 * (t1 - t0))
    out = {"command": "python benchmarks/bench_python_task.py --steps %d" % args.steps,
           "machine": platform.processor() or platform.machine(), "load": os.getloadavg()[0], "results": {}}
    base = np.median(times[kinds[0]])
    for kind in kinds:
        t = np.array(times[kind])
        out["results"][kind] = {"median_us": float(np.median(t)), "p99_us": float(np.percentile(t, 99)),
                                "extra_median_us": float(np.median(t) - base)}
        print(f"{kind:38s} median {np.median(t):7.1f} µs  p99 {np.percentile(t, 99):7.1f} µs  "
              f"(+{np.median(t) - base:5.1f} µs)")
    print(f"load {out['load']:.2f}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
