"""Reports of a campaign in its output folder.

    survival.md / survival.csv / survival.json   per scenario: boundary per seed, min / median
                                                 / max, cases run, errors, goal
    boundaries.png                               the boundaries per seed, one panel per scenario
    failures/<scenario>/seed<k>_<magnitude>.json every failed case: its Case and summary
    cases.json                                   every case's outcome (deterministic numbers)
"""

from __future__ import annotations

import csv
import json
import pathlib
from typing import Optional

__all__ = ["write_reports", "format_value", "markdown_table"]


def format_value(x: Optional[float], res, censored: Optional[str] = None) -> str:
    """A boundary for the table: "< easiest" when nothing survived, "≥ x" when censored above."""
    if x is None:
        return "none"
    text = f"{x:.4g}"
    if censored == "above":
        text = ("≥ " if res.harder == "up" else "≤ ") + text
    return text


def markdown_table(spec, scenarios: list) -> str:
    lines = [f"# Campaign {spec.name}: survival boundaries ({spec.robot})", "",
             f"Survival: {'no fall' if spec.survival == 'no_fall' else 'no fall and the robot checks'}; "
             f"case: {'distance %g m' % spec.distance if spec.steps is None else '%d steps' % spec.steps}. "
             "Boundary = hardest magnitude survived (all easier ones survived too); "
             "'≥ x': the hardest tried was survived; 'none': even the easiest failed.", "",
             "| scenario | kind | unit | harder | min | median | max | per seed | cases | errors | goal |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in scenarios:
        per_seed = ", ".join(f"{s.seed}: {format_value(s.boundary, r, s.censored)}"
                             + ("" if s.monotone else " (non-monotone)") for s in r.seeds)
        goal = "" if r.goal is None else f"{r.goal:g} {'ok' if r.goal_met else 'FAILED'}"
        cens = {s.boundary: s.censored for s in r.seeds}
        lines.append(f"| {r.name} | {r.kind} | {r.unit} | {r.harder} | "
                     f"{format_value(r.worst, r, cens.get(r.worst))} | {format_value(r.median, r)} | "
                     f"{format_value(r.best, r, cens.get(r.best))} | {per_seed} | {r.n_cases} | "
                     f"{len(r.errors)} | {goal} |")
    errors = [o for r in scenarios for o in r.errors]
    if errors:
        lines += ["", "Cases that could not run (counted as failures):", ""]
        lines += [f"- {o.case.scenario} seed {o.case.seed} magnitude {o.case.magnitude:g}: {o.error}"
                  for o in errors]
    return "\n".join(lines) + "\n"


def _write_csv(path: pathlib.Path, scenarios: list) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scenario", "kind", "unit", "harder", "seed", "boundary", "failed", "censored",
                    "monotone", "cases", "errors"])
        for r in scenarios:
            for s in r.seeds:
                w.writerow([r.name, r.kind, r.unit, r.harder, s.seed, s.boundary, s.failed,
                            s.censored or "", s.monotone, s.cases, s.errors])


def _plot(path: pathlib.Path, scenarios: list) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(scenarios)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 0.5, 3.2), squeeze=False)
    for ax, r in zip(axes[0], scenarios):
        seeds = [s.seed for s in r.seeds]
        for s in r.seeds:
            if s.failed is not None:  # the bracket: survived .. failed
                lo = s.boundary if s.boundary is not None else s.failed
                ax.plot([s.seed, s.seed], [lo, s.failed], color="0.7", lw=4, solid_capstyle="butt")
        ok = [(s.seed, s.boundary) for s in r.seeds if s.boundary is not None]
        if ok:
            ax.plot(*zip(*ok), "o", color="tab:green", label="survived")
        bad = [(s.seed, s.failed) for s in r.seeds if s.failed is not None]
        if bad:
            ax.plot(*zip(*bad), "x", color="tab:red", label="failed")
        if r.goal is not None:
            ax.axhline(r.goal, color="tab:blue", ls="--", lw=1, label="goal")
        ax.set_title(f"{r.name} ({r.kind})", fontsize=9)
        ax.set_xlabel("seed")
        ax.set_ylabel(f"boundary ({r.unit}, harder {r.harder})")
        ax.set_xticks(seeds)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _slug(x: float) -> str:
    return f"{x:.6g}".replace("-", "m").replace(".", "p")


def write_reports(out: pathlib.Path, spec, scenarios: list) -> dict:
    """Write every report; returns their paths by name."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {"markdown": out / "survival.md", "csv": out / "survival.csv", "json": out / "survival.json",
             "cases": out / "cases.json", "plot": out / "boundaries.png"}
    paths["markdown"].write_text(markdown_table(spec, scenarios))
    _write_csv(paths["csv"], scenarios)
    table = {"campaign": spec.name, "robot": spec.robot, "survival": spec.survival,
             "scenarios": [r.to_dict() for r in scenarios]}
    paths["json"].write_text(json.dumps(table, indent=1) + "\n")
    paths["cases"].write_text(json.dumps([o.to_dict() for r in scenarios for o in r.outcomes], indent=1) + "\n")
    for r in scenarios:
        for o in r.outcomes:
            if not o.survived:
                d = out / "failures" / r.name
                d.mkdir(parents=True, exist_ok=True)
                p = d / f"seed{o.case.seed}_{_slug(o.case.magnitude)}.json"
                p.write_text(json.dumps(o.to_dict(), indent=1) + "\n")
    _plot(paths["plot"], scenarios)
    return paths
