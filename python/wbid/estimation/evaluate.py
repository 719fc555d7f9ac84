"""Open-loop accuracy of the estimator along a crawl: the controller runs on the TRUE state and
the estimator beside it, compared with the simulator's truth every tick.

    PYTHONPATH=python python -m wbid.estimation.evaluate --robot hyq --distance 0.5 [--noise 1] [--seed 1]

Prints the base velocity error (RMS, max, LOCAL axes), tick-to-tick velocity change (estimate
vs truth), attitude error (roll/pitch/yaw as the rotation vector of R_trueᵀ R_est), position
drift per distance travelled, gyro / accelerometer bias errors, agreement of the estimated
contacts with MuJoCo's, and the wall time of sensors + estimator per tick.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from ..sim.sensors import SensorParams
from .sim_state import EstimatedState, planned_stance

__all__ = ["evaluate"]


def _rot(q):
    return pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()


def open_loop_recorder(sim, source):
    """(callback for :func:`wbid.walk.run_walk`, logs): the estimator ``source`` (an
    :class:`EstimatedState` of ``sim``) runs beside a controller on the true state; per tick the
    logs get the estimate (q, v) and the truth (qt, vt), the estimated and MuJoCo's contacts
    (c, ct), the estimated and true gyro biases (bg, bgt) and the update's wall time (cost, s)."""
    logs = {k: [] for k in ("q", "v", "qt", "vt", "c", "ct", "bg", "bgt", "cost")}
    feet = source.estimator.feet

    def callback(tick, wc, sol):
        if tick == 0:
            source.reset()  # the true initial state: the odometry frame is the world
            return
        t0 = time.perf_counter()
        q, v = source.update(planned_stance(wc))
        logs["cost"].append(time.perf_counter() - t0)
        qt, vt = sim.state()
        fc = sim.foot_contacts()
        for key, val in (("q", q), ("v", v), ("qt", qt), ("vt", vt), ("c", [source.contacts[f] for f in feet]),
                         ("ct", [fc[f][0] for f in feet]), ("bg", source.estimator.gyro_bias),
                         ("bgt", source.sensors.gyro_bias)):
            logs[key].append(np.array(val))

    return callback, logs


def evaluate(robot: str = "hyq", distance: float = 0.5, noise: float = 1.0, seed: int = 1) -> dict:
    """Run the crawl and return the metrics (SI units) as a dict."""
    from ..sim import MujocoSim
    from ..walk import run_walk

    sim = MujocoSim(robot)
    source = EstimatedState(sim, SensorParams().scaled(noise), seed=seed)
    callback, L = open_loop_recorder(sim, source)
    run_walk(robot, distance=distance, progress=False, sim=sim, callback=callback)
    A = {k: np.array(x) for k, x in L.items()}
    ev = A["v"][:, :3] - A["vt"][:, :3]
    att = np.array([pin.log3(_rot(qt).T @ _rot(q)) for q, qt in zip(A["q"], A["qt"])])
    travel = float(np.linalg.norm(A["qt"][-1, :2] - A["qt"][0, :2]))
    drift = float(np.linalg.norm(A["q"][-1, :2] - A["qt"][-1, :2]))
    est = source.estimator
    return dict(
        ticks=len(ev), travel=travel,
        vel_err_rms=np.sqrt(np.mean(ev ** 2, 0)), vel_err_max=np.abs(ev).max(0),
        vel_jump_rms=np.sqrt(np.mean(np.diff(A["v"][:, :3], axis=0) ** 2, 0)),
        vel_jump_rms_true=np.sqrt(np.mean(np.diff(A["vt"][:, :3], axis=0) ** 2, 0)),
        omega_err_rms=np.sqrt(np.mean((A["v"][:, 3:6] - A["vt"][:, 3:6]) ** 2, 0)),
        att_err_rms=np.sqrt(np.mean(att ** 2, 0)), att_err_final=att[-1],
        drift_xy=drift, drift_fraction=drift / travel if travel > 0 else float("nan"),
        z_err_final=float(A["q"][-1, 2] - A["qt"][-1, 2]),
        gyro_bias_err=est.gyro_bias - source.sensors.gyro_bias,
        accel_bias_err=est.accel_bias - source.sensors.accel_bias,
        contact_agreement=np.mean(A["c"] == A["ct"], 0),
        false_contact=float(np.mean(A["c"] & ~A["ct"])),
        cost_median_us=1e6 * float(np.median(A["cost"])), cost_p99_us=1e6 * float(np.percentile(A["cost"], 99)),
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="hyq")
    ap.add_argument("--distance", type=float, default=0.5)
    ap.add_argument("--noise", type=float, default=1.0, help="sensor noise scale (SensorParams.scaled)")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    np.set_printoptions(precision=4, suppress=True)
    for k, v in evaluate(a.robot, a.distance, a.noise, a.seed).items():
        print(f"{k:20s} {v}")


if __name__ == "__main__":
    main()
