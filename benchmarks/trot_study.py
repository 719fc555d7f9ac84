"""The trot's push and gain studies of docs/trot.md, as run there (MuJoCo, Go2 unless --robot).

    .venv/bin/python benchmarks/trot_study.py pushes [--robot go2] [--speed 1.0] [--fractions 0.3 0.5 0.7 1 1.5 2]
                                                     [--mapping wbid|jacobian]
    .venv/bin/python benchmarks/trot_study.py gains  [--robot go2] [--speed 1.0]

pushes: a 0.1 s push on the trunk, left and right, at t = 2.5 s of a 4 m trot, by fraction of the
robot's weight; one line per push (fell, contact slip, roll peak to peak, velocity error).
gains: a 2 m trot with the MPC's forces tracked (w_force = 1, the default), ignored (w_force = 0)
and alone (no CoM task, w_force = 10). The machine's load is printed first and last.
"""

import argparse
import dataclasses
import os

from wbid.robots import load_config
from wbid.sim.disturbances import Push
from wbid.trot_baseline import BASELINE_OVERRIDES, ForceMappingController
from wbid.walk import run_walk

KEYS = ("fell", "contact_slip_max", "base_roll_ptp", "base_pitch_ptp", "com_err_xy_rms", "velocity_err_fraction",
        "qp_failures")


def line(label: str, s: dict) -> str:
    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    return f"{label}: " + "  ".join(f"{k}={fmt(s[k])}" for k in KEYS)


def pushes(config, speed: float, fractions, mapping: str) -> None:
    import wbid

    mass = wbid.RobotModel.from_urdf_string(config.urdf_text(), wbid.BaseType.FreeFlyer).mass
    overrides = {"speed": speed, **(BASELINE_OVERRIDES if mapping == "jacobian" else {})}
    factory = ForceMappingController if mapping == "jacobian" else None
    for direction in ("left", "right"):
        for frac in fractions:
            push = Push(frac * mass * 9.81, direction, 0.1, time=2.5)
            r = run_walk(config, distance=4.0, gait="trot", gait_overrides=overrides, progress=False,
                         disturbances=[push], controller_factory=factory)
            print(line(f"{config.name} {mapping} {direction} {frac:g} mg ({frac * mass * 9.81:.0f} N)", r.summary),
                  flush=True)


def gains(config, speed: float) -> None:
    g = config.trot_gains
    for label, gk in (("w_force=1 (default)", g), ("w_force=0", dataclasses.replace(g, w_force=0.0)),
                      ("no CoM task, w_force=10", dataclasses.replace(g, w_com=0.0, w_force=10.0))):
        r = run_walk(config, distance=2.0, gait="trot", gait_overrides={"speed": speed}, gains=gk, progress=False)
        print(line(f"{config.name} {label}", r.summary), flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=["pushes", "gains"])
    parser.add_argument("--robot", default="go2")
    parser.add_argument("--speed", type=float, default=None, help="m/s (default: the config's [trot] speed)")
    parser.add_argument("--fractions", type=float, nargs="+", default=[0.3, 0.5, 0.7, 1.0, 1.5, 2.0])
    parser.add_argument("--mapping", choices=["wbid", "jacobian"], default="wbid")
    args = parser.parse_args()
    config = load_config(args.robot)
    speed = args.speed if args.speed is not None else float(dict(config.trot).get("speed", 0.5))
    print(f"load average {os.getloadavg()[0]:.2f}")
    if args.study == "pushes":
        pushes(config, speed, args.fractions, args.mapping)
    else:
        gains(config, speed)
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
