"""Convex MPC (wbid.ConvexMpc) solve times in the loop it serves: Go2 trotting in MuJoCo at 1 m/s
(`wbid trot`'s plan and controller, 0.3 s period, the MPC every 10 ms from the controller's
state), per horizon and QP backend: the condensing (build), the QP and the whole call, median and
p99 over every solve of the run. Wall time: quote the machine's load (printed).

    .venv/bin/python benchmarks/mpc.py [--horizons 10 16] [--distance 4]
"""

import argparse
import os

import numpy as np

import wbid.trot_mpc as trot_mpc
from wbid.walk import run_walk


def run(horizon: int, solver: str, distance: float) -> dict:
    builds = []
    solve = trot_mpc.TrotMpc._solve

    def timed(self, t):  # the ConvexMpc's own build time of each solve
        solve(self, t)
        builds.append(self.mpc.build_time)

    trot_mpc.TrotMpc._solve = timed
    try:
        r = run_walk("go2", distance=distance, gait="trot", progress=False,
                     gait_overrides={"speed": 1.0, "horizon": horizon, "solver": solver})
    finally:
        trot_mpc.TrotMpc._solve = solve
    s = r.summary
    assert not s["fell"] and s["mpc_failures"] == 0, s
    return {"build": float(np.median(builds)), "qp": s["mpc_qp_median_us"], "qp_p99": s["mpc_qp_p99_us"],
            "total": s["mpc_time_median_us"], "total_p99": s["mpc_time_p99_us"], "solves": s["mpc_solves"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=int, nargs="+", default=[10, 16])
    parser.add_argument("--distance", type=float, default=4.0)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| horizon | solver | solves | build median | QP median / p99 | call median / p99 (us) |")
    print("|---|---|---|---|---|---|")
    for n in args.horizons:
        for solver in ("daqp", "eiquadprog"):
            x = run(n, solver, args.distance)
            print(f"| {n} | {solver} | {x['solves']} | {x['build']:.0f} | {x['qp']:.0f} / {x['qp_p99']:.0f} | "
                  f"{x['total']:.0f} / {x['total_p99']:.0f} |", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
