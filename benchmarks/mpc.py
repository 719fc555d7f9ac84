"""Convex MPC (wbid.ConvexMpc) solve times: a Go2-sized robot (15 kg) trotting at 1 m/s, the
contact schedule of a 0.5 s trot, 200 solves per horizon and backend; build (condensing) and QP
solve medians and the p99 of their sum, printed as a table. Wall time: run it on an idle machine
and quote the load.

    .venv/bin/python benchmarks/mpc.py [--horizons 10 16] [--solves 200]
"""

import argparse
import os

import numpy as np

import wbid
from wbid.gait import GAITS, GaitSchedule


def run(horizon: int, solver: str, solves: int) -> tuple[float, float, float]:
    s = wbid.ConvexMpcSettings()
    s.horizon, s.dt, s.mass, s.inertia = horizon, 0.03, 15.0, np.diag([0.1, 0.25, 0.3])
    s.mu, s.max_normal_force, s.solver = 0.6, 300.0, solver
    s.state_weights = np.array([1, 1, 1, 0, 0, 50, 0, 0, 1, 1, 1, 1.0])
    mpc = wbid.ConvexMpc(4, s)
    feet = np.array([[0.19, 0.12, 0], [0.19, -0.12, 0], [-0.19, 0.12, 0], [-0.19, -0.12, 0]]).T
    sched = GaitSchedule(GAITS["trot"], {0: "LF", 1: "RF", 2: "LH", 3: "RH"})
    x0 = np.zeros(12)
    x0[5], x0[9] = 0.3, 0.9
    build, solve = [], []
    for it in range(solves):
        t = 0.01 * it
        xref = np.tile(x0[:, None], (1, horizon))
        xref[9] = 1.0
        xref[3] = 1.0 * s.dt * np.arange(1, horizon + 1)
        if not mpc.solve(x0, xref, sched.contact_table(t, s.dt, horizon).astype(float), feet):
            raise RuntimeError(f"the MPC failed at solve {it}")
        build.append(mpc.build_time)
        solve.append(mpc.solve_time)
    return float(np.median(build)), float(np.median(solve)), float(np.percentile(np.add(build, solve), 99))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=int, nargs="+", default=[10, 16])
    parser.add_argument("--solves", type=int, default=200)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| horizon | solver | build median (us) | solve median (us) | total p99 (us) |")
    print("|---|---|---|---|---|")
    for n in args.horizons:
        for solver in ("daqp", "eiquadprog"):
            b, q, p99 = run(n, solver, args.solves)
            print(f"| {n} | {solver} | {b:.0f} | {q:.0f} | {p99:.0f} |")


if __name__ == "__main__":
    main()
