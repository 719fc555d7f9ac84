"""Soft terrain experiments (STANCE): HyQ on compliant MuJoCo ground, rigid vs compliant contacts.

    python examples/soft_terrain.py                      # everything, ~4 min, writes docs/soft_terrain/
    python examples/soft_terrain.py --only stand scan    # parts: stand scan mismatch estimate walk horizon
    python examples/soft_terrain.py --quick              # shorter runs

Compliant variants: "T=1 ms" is the one-tick force law (horizon = dt, the first version; trunk
task unless marked "CoM task"), "T=20 ms" the default preview horizon (CoM task); see
wbid.soft.controller.

Parts:
  stand     standing on K = 10 kN/m, D = 200 N s/m per foot with a CoM disturbance (steps, sways):
            rigid contacts (CoM task, as the walk controller; and with the trunk task) vs
            compliant contacts with the true K, D: one tick (penetration open loop / blended /
            re-synced; and with the CoM task, ill-posed) and the 20 ms horizon;
  scan      terrain stiffness 5 / 10 / 20 kN/m and the rigid floor, mild and aggressive lateral sway;
  mismatch  compliant controller with K × 0.5, 1, 2 (D true);
  estimate  online RLS stiffness estimation, standing with the front feet on a soft patch and the
            hind feet on the rigid floor (estimates fed into the compliant contacts);
  walk      crawl 0.5 m on soft ground (rigid vs compliant), and walking from the rigid floor
            onto a soft patch with the estimator feeding the compliant contacts;
  horizon   preview horizon T = 1 … 100 ms (CoM task from 10 ms on, as position_task="auto"; and
            20 ms with the trunk task) on the fast lateral and vertical sways, the mild sway and
            the crawl.

Outputs (``--out``): PNG figures, ``results.json`` (all metrics), ``tables.md`` (the tables of
docs/soft_terrain.md). All metrics are measured on the simulator.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np

from wbid.soft import ContactModel, EstimatorParams, TerrainEstimator, auto_position_task
from wbid.soft import plots
from wbid.soft.experiments import Disturbance, Terrain, run_estimation, run_soft_walk, run_stand

K, D = 1e4, 200.0
DT = 1e-3  # control period = MuJoCo time step
HORIZON = 0.02  # ContactModel's default preview horizon
HORIZONS = (DT, 0.01, 0.02, 0.03, 0.05, 0.1)  # the horizon scan
FEET = ("lh_foot", "lf_foot", "rh_foot", "rf_foot")

DISTURBANCES = {
    "step z −3 cm": Disturbance("step", -0.03, (0, 0, 1), t0=1.0),
    "step y +3 cm": Disturbance("step", 0.03, (0, 1, 0), t0=1.0),
    "sway y ±3 cm 1 Hz": Disturbance("sway", 0.03, (0, 1, 0), 1.0),
    "sway z ±2 cm 2 Hz": Disturbance("sway", 0.02, (0, 0, 1), 2.0),
    "sway y ±2 cm 3 Hz": Disturbance("sway", 0.02, (0, 1, 0), 3.0),
    "sway z ±2 cm 3 Hz": Disturbance("sway", 0.02, (0, 0, 1), 3.0),
}
MILD, AGGRESSIVE, FAST_Z = "sway y ±3 cm 1 Hz", "sway y ±2 cm 3 Hz", "sway z ±2 cm 3 Hz"

STAND_COLUMNS = [
    ("com_err_rms", "CoM RMS mm", 1e3, ".2f"), ("base_z_ptp", "z p-p mm", 1e3, ".2f"),
    ("roll_ptp", "roll p-p °", 1, ".3f"), ("pitch_ptp", "pitch p-p °", 1, ".3f"),
    ("pen_max", "pen max mm", 1e3, ".1f"), ("pen_model_err_rms", "ε model err mm", 1e3, ".2f"),
    ("force_err_rms", "f_QP − f_sim N", 1, ".1f"), ("slip_max", "slip mm", 1e3, ".1f"),
    ("tau_max", "max τ N m", 1, ".0f"), ("qp_failures", "QP fail", 1, "d"), ("fell", "fell", None, ""),
]


def compliant(k=K, d=D, horizon=HORIZON, **kw) -> ContactModel:
    """Compliant contacts with preview ``horizon`` (s; DT = the one-tick model)."""
    return ContactModel("compliant", k, d, horizon=None if horizon <= DT else horizon, **kw)


def t_label(horizon) -> str:
    return f"T={1e3 * horizon:g} ms"


ONE_TICK, DEFAULT = "compliant T=1 ms blend", f"compliant {t_label(HORIZON)}, CoM task"


def variants(k=K, d=D):
    """(label, contact model, position task) of the standing comparison."""
    return [
        ("rigid, CoM task", ContactModel("rigid"), "com"),
        ("rigid, trunk task", ContactModel("rigid"), "trunk"),
        ("compliant T=1 ms open", compliant(k, d, DT, sync="open"), "trunk"),
        (ONE_TICK, compliant(k, d, DT, sync="blend"), "trunk"),
        ("compliant T=1 ms resync", compliant(k, d, DT, sync="resync"), "trunk"),
        ("compliant T=1 ms blend, CoM task", compliant(k, d, DT, sync="blend"), "com"),
        (DEFAULT, compliant(k, d), "com"),
    ]


def _cell(v, scale, fmt):
    if scale is None:
        return "yes" if v else "no"
    if isinstance(v, float) and not np.isfinite(v):
        return "–"
    return format(int(v) if fmt == "d" else v * scale, fmt)


def table(rows, columns, keys=("disturbance", "label")) -> str:
    head = list(keys) + [c[1] for c in columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [str(r[k]) for k in keys] + [_cell(r[c[0]], c[2], c[3]) for c in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def stand_row(run, disturbance_name, **extra):
    return {"disturbance": disturbance_name, "label": run.label, **extra, **run.metrics}


def stand(rows, dname, cm, terrain, duration, label, position_task="auto", **extra):
    """One standing run under DISTURBANCES[dname] (not stopped at a fall): its row (with ``extra``)
    appended to ``rows``, its CoM error printed."""
    t0 = time.perf_counter()
    run = run_stand(cm, terrain, DISTURBANCES[dname], duration=duration, position_task=position_task,
                    label=label, stop_on_fall=False)
    rows.append(stand_row(run, dname, **extra))
    print(f"  {' '.join(str(v) for v in extra.values())} {dname:20s} {label:28s} "
          f"CoM {1e3 * run.metrics['com_err_rms']:7.2f} mm  ({time.perf_counter() - t0:.1f} s)", flush=True)
    return run


# ------------------------------------------------------------------------------------------------


def part_stand(out, duration, report):
    terrain = Terrain.soft(K, D)
    rows, keep = [], {}
    for dname in DISTURBANCES:
        for label, cm, pt in variants():
            run = stand(rows, dname, cm, terrain, duration, label, pt)
            if dname in (MILD, AGGRESSIVE, FAST_Z, "step z −3 cm") and label in (
                    "rigid, CoM task", ONE_TICK, DEFAULT):
                keep.setdefault(dname, []).append(run)
    for dname, runs in keep.items():
        slug = dname.split()[0] + "_" + dname.split()[1] + ("_fast" if "3 Hz" in dname else "")
        p = plots.plot_stand_comparison(runs, out / f"stand_{slug}.png",
                                        title=f"HyQ standing on K = {K:.0f} N/m, D = {D:.0f} N s/m: {dname}")
        print(f"  figure {p}")
    report.append("### Standing on K = 10 kN/m, D = 200 N s/m per foot\n")
    report.append(table(rows, STAND_COLUMNS))
    return rows


def part_scan(out, duration, report):
    rows = []
    for k in (5e3, 1e4, 2e4, None):
        # None: MuJoCo's rigid default floor (K_eq ≈ 9.9e4 N/m, B_eq ≈ 4.0e3 N s/m)
        terrain = Terrain.rigid() if k is None else Terrain.soft(k, D)
        kc, dc = (9.9e4, 4.0e3) if k is None else (k, D)
        for dname in (MILD, AGGRESSIVE):
            for label, cm, pt in (v for v in variants(kc, dc) if v[0] in ("rigid, CoM task", ONE_TICK,
                                                                          DEFAULT)):
                stand(rows, dname, cm, terrain, duration, label, pt,
                      K="rigid floor" if k is None else f"{k / 1e3:.0f} kN/m")
    report.append("\n### Terrain stiffness scan (D = 200 N s/m; rigid floor: compliant contacts with "
                  "K = 99 kN/m, D = 4 kN s/m)\n")
    report.append(table(rows, STAND_COLUMNS, keys=("K", "disturbance", "label")))
    return rows


def part_mismatch(out, duration, report):
    rows = []
    terrain = Terrain.soft(K, D)
    for dname in (MILD, AGGRESSIVE, "step z −3 cm"):
        for horizon, sync in ((DT, "blend"), (DT, "open"), (HORIZON, "blend")):
            for s in (0.5, 1.0, 2.0):
                cm = compliant(K * s, D, horizon, sync=sync)
                label = f"{t_label(horizon)} {sync if horizon == DT else 'CoM'} K×{s:g}"
                stand(rows, dname, cm, terrain, duration, label)
        stand(rows, dname, ContactModel("rigid"), terrain, duration, "rigid")
    p = plots.plot_mismatch(rows, out / "mismatch.png")
    print(f"  figure {p}")
    report.append("\n### Stiffness mismatch (terrain K = 10 kN/m; controller K × 0.5 / 1 / 2, D true)\n")
    report.append(table(rows, STAND_COLUMNS))
    return rows


def part_estimate(out, duration, report):
    rows = []
    run, est = run_estimation(Terrain.front_soft(K, D), duration=duration,
                              disturbance=Disturbance("sway", 0.03, (1.0, 0.0, 0.0), 1.0))
    truth = run.logs["truth"]
    p = plots.plot_estimation(run, truth, out / "estimator_stand.png",
                              title="standing, front feet on a soft patch (10 kN/m), hind feet on the rigid floor")
    print(f"  figure {p}")
    t = run.logs["t"]
    for j, f in enumerate(run.feet):
        kt, dtr = truth[f]
        k_log = run.logs["k_est"][:, j]
        bad = np.nonzero(np.abs(k_log / kt - 1) > 0.2)[0]
        t20 = float(t[bad[-1] + 1]) if len(bad) and bad[-1] + 1 < len(t) else (0.0 if not len(bad) else float("nan"))
        e = est[f]
        rows.append({"foot": f, "K true": kt, "K est": e.stiffness, "K err %": 100 * (e.stiffness / kt - 1),
                     "D true": dtr, "D est": e.damping, "t within 20 %": t20, "samples": e.samples})
    lines = ["| foot | K true (N/m) | K est | K err % | D true (N s/m) | D est | within 20 % from t (s) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['foot']} | {r['K true']:.4g} | {r['K est']:.4g} | {r['K err %']:+.1f} | "
                     f"{r['D true']:.4g} | {r['D est']:.4g} | {r['t within 20 %']:.2f} |")
    m = run.metrics
    report.append(f"\n### Online stiffness estimation, standing ({duration:g} s, fore-aft sway ±3 cm at 1 Hz)\n")
    report.append("\n".join(lines))
    report.append(f"\nController (compliant, fed with the estimates): CoM RMS {1e3 * m['com_err_rms']:.2f} mm, "
                  f"QP failures {m['qp_failures']}, fell {m['fell']}.")
    for r in rows:
        print(f"  {r['foot']}: K {r['K est']:.4g} (true {r['K true']:.4g}, {r['K err %']:+.1f} %), "
              f"D {r['D est']:.4g} (true {r['D true']:.4g}), within 20 % from {r['t within 20 %']:.2f} s")
    return rows


WALK_KEYS = [("distance", "distance m", 1, ".3f"), ("com_err_3d_rms", "CoM RMS mm", 1e3, ".2f"),
             ("com_err_3d_max", "CoM max mm", 1e3, ".2f"), ("swing_err_max", "swing err mm", 1e3, ".1f"),
             ("foot_slip_max", "slip mm", 1e3, ".2f"), ("contact_slip_max", "contact slip mm", 1e3, ".2f"),
             ("tau_ratio_max", "max τ/limit", 1, ".2f"), ("base_z_ptp", "z p-p mm", 1e3, ".2f"),
             ("base_roll_ptp", "roll p-p °", 180 / math.pi, ".3f"),
             ("base_pitch_ptp", "pitch p-p °", 180 / math.pi, ".3f"),
             ("qp_failures", "QP fail", 1, "d"), ("fell", "fell", None, "")]


# A crawl whose CoM shifts are fast enough for the terrain to matter (peak CoM acceleration
# ≈ 7 m/s², as in the fast sways); the default crawl shifts in 0.6 s.
DYNAMIC_CRAWL = {"com_shift_duration": 0.2, "swing_duration": 0.25}


def walk(rows, terrain_name, label, cm, terrain, distance, **kw):
    """One crawl (position_task "auto"): its row appended to ``rows``, its CoM error printed."""
    t0 = time.perf_counter()
    r = run_soft_walk(cm, terrain, distance=distance, **kw)
    rows.append({"terrain": terrain_name, "label": label, **r.summary})
    print(f"  walk {terrain_name:28s} {label:32s} CoM RMS {1e3 * r.summary['com_err_3d_rms']:.2f} mm  "
          f"({time.perf_counter() - t0:.1f} s)", flush=True)
    return r


def part_walk(out, distance, patch_distance, report):
    results, rows = {}, []
    terrain = Terrain.soft(K, D)
    for label, cm in (("rigid", ContactModel("rigid")),
                      (ONE_TICK, compliant(horizon=DT, sync="blend")),
                      ("compliant T=1 ms open", compliant(horizon=DT, sync="open", ground_height=None)),
                      (DEFAULT, compliant())):
        results[label] = walk(rows, "soft 10 kN/m", label, cm, terrain, distance)
    p = plots.plot_walk_comparison(results, out / "walk_soft.png",
                                   title=f"crawl {distance:g} m on K = {K:.0f} N/m, D = {D:.0f} N s/m")
    print(f"  figure {p}")
    # softer ground; the posture task on the compliant stance legs (ContactModel.stance_posture)
    k5, d5 = 5e3, 100.0
    for label, cm in (("rigid", ContactModel("rigid")), (DEFAULT, compliant(k5, d5)),
                      (DEFAULT + ", stance posture", compliant(k5, d5, stance_posture=True))):
        walk(rows, "soft 5 kN/m, D 100", label, cm, Terrain.soft(k5, d5), distance)
    # the dynamic crawl: on the rigid floor, then on the soft ground
    walk(rows, "rigid floor, dynamic crawl", "rigid", ContactModel("rigid"), Terrain.rigid(), distance,
         gait_overrides=DYNAMIC_CRAWL)
    for label, cm in (("rigid", ContactModel("rigid")), (DEFAULT, compliant())):
        walk(rows, "soft 10 kN/m, dynamic crawl", label, cm, terrain, distance, gait_overrides=DYNAMIC_CRAWL)
    # walking from the rigid floor onto a soft patch, estimator feeding the compliant contacts
    x0 = 0.45
    prior = EstimatorParams()
    walk(rows, f"rigid → soft patch (x > {x0} m)", "rigid", ContactModel("rigid"),
         Terrain.front_soft(K, D, x0=x0), patch_distance)
    for horizon in (DT, HORIZON):  # the estimator table and figure: the last (default) one
        est = TerrainEstimator(FEET, prior)
        r = walk(rows, f"rigid → soft patch (x > {x0} m)", f"compliant {t_label(horizon)} + estimator",
                 compliant(prior.k0, prior.d0, horizon, sync="blend"), Terrain.front_soft(K, D, x0=x0),
                 patch_distance, estimator=est)
    p = plots.plot_walk_estimation(r, out / "estimator_walk.png", x0,
                                   title=f"walking {patch_distance:g} m from the rigid floor onto a 10 kN/m patch")
    print(f"  figure {p}")
    L = r.logs
    t = L["t"][: len(L["k_est"])]
    lines = ["| foot | first patch contact t (s) | K est 0.5 s later | on-patch stance time within 20 % | "
             "K est at end | MuJoCo K_eq at end |", "|---|---|---|---|---|---|"]
    est_rows = []
    for j, f in enumerate(r.feet_names):
        on = (L["feet"][: len(t), j, 0] > x0 + 0.01) & L["contact"][: len(t), j]
        i0 = int(np.argmax(on)) if on.any() else None
        kt = L["k_true"][:, j]
        kt_end = float(kt[np.isfinite(kt)][-1])
        k_half = float(L["k_est"][min(i0 + 500, len(t) - 1), j]) if i0 is not None else float("nan")
        frac = float(np.mean(np.abs(L["k_est"][on, j] / K - 1) <= 0.2)) if on.any() else float("nan")
        est_rows.append({"foot": f, "t_on": float(t[i0]) if i0 is not None else float("nan"), "k_half": k_half,
                         "frac_within_20": frac, "k_end": est[f].stiffness, "k_true_end": kt_end})
        lines.append(f"| {f} | {t[i0] if i0 is not None else float('nan'):.2f} | {k_half:.4g} | {100 * frac:.1f} % | "
                     f"{est[f].stiffness:.4g} | {kt_end:.4g} |")
    report.append(f"\n### Crawl on soft ground ({distance:g} m) and onto a soft patch ({patch_distance:g} m)\n")
    report.append(table(rows, WALK_KEYS, keys=("terrain", "label")))
    report.append(f"\nEstimator while walking onto the patch ({t_label(HORIZON)}):\n")
    report.append("\n".join(lines))
    return rows + est_rows


HORIZON_COLUMNS = [c for c in STAND_COLUMNS if c[0] in (
    "com_err_rms", "base_z_ptp", "roll_ptp", "pitch_ptp", "force_err_rms", "slip_max", "tau_max",
    "qp_failures", "fell")]


def part_horizon(out, duration, distance, report):
    """Rigid vs the preview horizon T (position_task "auto": trunk task below 10 ms, CoM task
    from 10 ms on; plus 20 ms with the trunk task, which isolates the horizon from the task)."""
    models = [(None, ContactModel("rigid"), "com")]
    for T in HORIZONS:
        cm = compliant(horizon=T)
        models.append((T, cm, auto_position_task(cm, DT)))
    models.append((HORIZON, compliant(), "trunk"))
    terrain = Terrain.soft(K, D)
    stand_rows, walk_rows = [], []
    for dname in (AGGRESSIVE, FAST_Z, MILD, f"crawl {distance:g} m"):
        for T, cm, pt in models:
            task = "CoM" if pt == "com" else pt
            label = "rigid" if T is None else f"compliant {t_label(T)}, {task} task"
            row = {"disturbance": dname, "label": label, "horizon": T, "task": task}
            if dname in DISTURBANCES:
                m = run_stand(cm, terrain, DISTURBANCES[dname], duration=duration, position_task=pt,
                              label=label, stop_on_fall=False).metrics
                rows, rms = stand_rows, m["com_err_rms"]
            else:
                m = run_soft_walk(cm, terrain, distance=distance, position_task=pt).summary
                rows, rms = walk_rows, m["com_err_3d_rms"]
            rows.append({**row, **m, "com_rms": rms})
            print(f"  {dname:20s} {label:32s} CoM RMS {1e3 * rms:7.2f} mm", flush=True)
    p = plots.plot_horizon_scan(stand_rows + walk_rows, out / "horizon.png")
    print(f"  figure {p}")
    report.append("\n### Preview horizon scan (K = 10 kN/m, D = 200 N s/m, blend; position_task \"auto\": "
                  "trunk task below T = 10 ms, CoM task from 10 ms on)\n")
    report.append(table(stand_rows, HORIZON_COLUMNS))
    report.append("")
    report.append(table(walk_rows, WALK_KEYS))
    return stand_rows + walk_rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent.parent / "docs" / "soft_terrain"))
    ap.add_argument("--only", nargs="*", default=["stand", "scan", "mismatch", "estimate", "walk", "horizon"])
    ap.add_argument("--quick", action="store_true", help="shorter runs (2.5 s stands, 0.3 m walks)")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    dur = 2.5 if args.quick else 4.0
    results, report = {}, []
    wall = time.perf_counter()
    parts = {
        "stand": lambda: part_stand(out, dur, report),
        "scan": lambda: part_scan(out, dur, report),
        "mismatch": lambda: part_mismatch(out, dur, report),
        "estimate": lambda: part_estimate(out, dur, report),
        "walk": lambda: part_walk(out, 0.3 if args.quick else 0.5, 0.8 if args.quick else 1.2, report),
        "horizon": lambda: part_horizon(out, dur, 0.3 if args.quick else 0.5, report),
    }
    for name in args.only:
        print(f"[{name}]", flush=True)
        results[name] = parts[name]()
    with open(out / "results.json", "w") as f:
        json.dump(results, f, indent=1, default=lambda o: o.item() if hasattr(o, "item") else str(o))
    (out / "tables.md").write_text("\n".join(report) + "\n")
    print("\n".join(report))
    print(f"\nwritten {out}/results.json, {out}/tables.md ({time.perf_counter() - wall:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
