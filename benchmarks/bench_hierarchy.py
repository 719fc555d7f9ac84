"""The cost of strictness: the weighted step and the 4-level hierarchy side by side, same robot,
same tasks, same (q, v) sequence, timed the same way (the controller's own Solution.timings.total:
the whole step, model update included; no Python inside).

HyQ on three feet (one swinging): CoM ≻ swing foot ≻ trunk ≻ posture. Talos on two soles:
CoM ≻ left hand ≻ torso ≻ posture. The two controllers alternate tick by tick, so the machine's
load falls on both alike.

    OMP_NUM_THREADS=1 python benchmarks/bench_hierarchy.py [--ticks 3000] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

import wbid
from wbid import problems

LEVELS = {"hyq": ("com", "swing", "trunk", "posture"), "talos": ("com", "hand", "torso", "posture")}


def _hyq(priorities: bool):
    robot, ctrl, q, com = problems.hyq_standing("reduced", "auto", n_feet=3)
    swing = wbid.FrameTask(robot, "rh_foot", name="swing", type=wbid.FrameTaskType.Position, kp=200.0, kd=30.0)
    ctrl.add_task(swing)
    ctrl.update(q, np.zeros(robot.nv))
    swing.set_reference(ctrl.state.frame_position(robot.frame_id("rh_foot")) + np.array([0.0, 0.0, 0.05]))
    return robot, ctrl, q, _prioritise(ctrl, LEVELS["hyq"], priorities)


def _talos(priorities: bool):
    robot, ctrl, q, com = problems.talos_standing("reduced", "auto")
    hand = wbid.FrameTask(robot, "gripper_left_joint", name="hand", type=wbid.FrameTaskType.Position,
                          kp=100.0, kd=20.0)
    hand.set_reference(np.array([0.5, 0.4, 1.0]))
    torso = wbid.FrameTask(robot, "torso_2_link", name="torso", type=wbid.FrameTaskType.Orientation,
                           weight=0.5, kp=100.0, kd=20.0)
    torso.set_reference(np.zeros(3), np.eye(3))
    ctrl.add_task(hand)
    ctrl.add_task(torso)
    return robot, ctrl, q, _prioritise(ctrl, LEVELS["talos"], priorities)


def _prioritise(ctrl, names, priorities):
    for k, name in enumerate(names):
        ctrl.task(name).priority = k if priorities else 0
    return ctrl.hierarchical


def _states(robot, q0, ticks, rng):
    """A smooth sway of the joints and the base: (q, v) per tick."""
    phase = rng.uniform(0, 2 * np.pi, robot.nv)
    t = np.arange(ticks) * 1e-3
    for k in range(ticks):
        q = q0.copy()
        q[7:] += 0.05 * np.sin(2 * np.pi * t[k] + phase[6:])
        v = np.zeros(robot.nv)
        v[6:] = 0.05 * 2 * np.pi * np.cos(2 * np.pi * t[k] + phase[6:])
        yield q, v


def bench(name: str, ticks: int) -> dict:
    make = _hyq if name == "hyq" else _talos
    robot, weighted, q0, flat = make(False)
    _, strict, _, hier = make(True)
    assert not flat and hier
    times = {"weighted": [], "hierarchy": []}
    for q, v in _states(robot, q0, ticks, np.random.default_rng(0)):
        for key, ctrl in (("weighted", weighted), ("hierarchy", strict)):
            sol = ctrl.step(q, v)
            if not sol.ok:
                raise RuntimeError(f"{name} {key}: {sol.message}")
            times[key].append(sol.timings.total)
    out = {}
    for key, t in times.items():
        t = np.array(t[ticks // 10:])  # warm-up out
        out[key] = {"median_us": float(np.median(t)), "p99_us": float(np.percentile(t, 99))}
    out["ratio_median"] = out["hierarchy"]["median_us"] / out["weighted"]["median_us"]
    levels = strict.solution.levels
    out["levels"] = [{"priority": r.priority, "residual": r.residual, "time_us": r.time} for r in levels]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=3000)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    load = os.getloadavg()[0]
    results = {"load_1min": load, "ticks": args.ticks}
    print(f"load {load:.2f}, {args.ticks} ticks per robot, the two controllers alternating")
    for name in ("hyq", "talos"):
        r = bench(name, args.ticks)
        results[name] = r
        print(f"{name:6s} weighted  median {r['weighted']['median_us']:7.1f} us  p99 {r['weighted']['p99_us']:7.1f} us")
        print(f"{name:6s} 4 levels  median {r['hierarchy']['median_us']:7.1f} us  p99 {r['hierarchy']['p99_us']:7.1f} us"
              f"  (x{r['ratio_median']:.2f})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
