"""Friction a crawl's controller spends against the least its motion needs (figures, not a test).

    python benchmarks/friction_need.py [--distance 2.0] [--floor-friction 0.3] [--estimator ekf]
                                       [--seed 1] [--top 20] [--json benchmarks/friction_need.json]

Runs HyQ's default crawl in MuJoCo, then at the ``--top`` ticks where the controller's forces
spend the most friction (|f_t| / f_n of the loaded stance feet: the walk's friction_used) finds
the least any distribution of the same net contact wrench over the same stance feet needs
(tests/python/friction_reference.py: bisection on linear programs, a 16-facet pyramid around the
cone, so "need" is a lower bound and the ratio used / need an upper bound).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
from friction_reference import worst_friction_ticks  # noqa: E402

import wbid  # noqa: E402
from wbid.sim.disturbances import FloorFriction  # noqa: E402
from wbid.walk import run_walk  # noqa: E402


def friction_need(result, top: int) -> list[dict]:
    """The ``top`` ticks of largest friction used: t, used, need, used / need, stance feet."""
    L = result.logs
    weight = wbid.load_robot("hyq").mass * 9.81  # loaded feet carry >= 5 % of it, as in the walk's metric
    return [{"t": float(L["t"][k]), "used": used, "need": need, "ratio": used / need,
             "stance_feet": int(L["stance"][k].sum())}
            for k, used, need in worst_friction_ticks(L, weight, top)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distance", type=float, default=2.0)
    ap.add_argument("--floor-friction", type=float, default=None)
    ap.add_argument("--estimator", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--top", type=int, default=20)
    ap.add_argument("--json", default=None, help="append the figures to this JSON file")
    args = ap.parse_args()
    disturbances = [] if args.floor_friction is None else [FloorFriction(args.floor_friction)]
    result = run_walk("hyq", distance=args.distance, disturbances=disturbances,
                      estimator=args.estimator, seed=args.seed, progress=False)
    rows = friction_need(result, args.top)
    worst = max(rows, key=lambda r: r["ratio"])
    out = {
        "command": " ".join(["python", "benchmarks/friction_need.py", *sys.argv[1:]]),
        "distance": result.summary["distance"], "fell": result.summary["fell"],
        "friction_used_max": result.summary["friction_used_max"],
        "need_at_used_max": rows[0]["need"], "ratio_at_used_max": rows[0]["ratio"],
        "worst_ratio_of_top": worst["ratio"], "top": rows,
    }
    print(f"walked {out['distance']:.3f} m, fell {out['fell']}; friction used max {out['friction_used_max']:.3f}, "
          f"the motion needing {out['need_at_used_max']:.3f} there ({out['ratio_at_used_max']:.2f}x); "
          f"worst of the top {args.top}: {worst['used']:.3f} vs {worst['need']:.3f} ({worst['ratio']:.2f}x, "
          f"t = {worst['t']:.3f} s, {worst['stance_feet']} feet)")
    if args.json:
        path = pathlib.Path(args.json)
        data = json.loads(path.read_text()) if path.exists() else []
        path.write_text(json.dumps(data + [out], indent=1) + "\n")


if __name__ == "__main__":
    main()
