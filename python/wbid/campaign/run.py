"""Run a campaign: units → executor → survival boundaries → reports (and failure videos)."""

from __future__ import annotations

import dataclasses
import pathlib
import sys
from typing import Callable, Optional

from .executors import run_units
from .report import write_reports
from .results import ScenarioResult, aggregate
from .spec import CampaignSpec
from .units import make_units

__all__ = ["CampaignResult", "run_campaign"]


@dataclasses.dataclass
class CampaignResult:
    spec: CampaignSpec
    scenarios: list  # ScenarioResult
    paths: dict  # report name -> path ({} without an output folder)

    @property
    def n_cases(self) -> int:
        return sum(r.n_cases for r in self.scenarios)

    @property
    def failed_goals(self) -> list[str]:
        return [f"{r.name}: boundary {r.worst} {r.unit} does not reach the goal {r.goal:g}"
                for r in self.scenarios if r.goal_met is False]

    @property
    def errors(self) -> list:
        return [o for r in self.scenarios for o in r.errors]

    def table(self) -> dict:
        """The deterministic content of survival.json."""
        return {r.name: r.to_dict() for r in self.scenarios}


def _stderr_progress(done: int, total: int, label: str) -> None:
    print(f"[{done}/{total}] {label} done", file=sys.stderr, flush=True)


def _boundary_failure(r: ScenarioResult):
    """The failed case just past the least robust seed's boundary (the 'worst failure')."""
    worst = min(r.seeds, key=lambda s: r._key(s.boundary) if s.failed is not None else float("inf"))
    if worst.failed is None:
        return None
    return next(o for o in r.outcomes if o.case.seed == worst.seed and o.case.magnitude == worst.failed)


def _record_videos(out: pathlib.Path, scenarios: list) -> None:
    """Re-run (cases are deterministic) the worst failure of each scenario with a plot and video."""
    from .cases import run_case

    for r in scenarios:
        o = _boundary_failure(r)
        if o is None:
            continue
        d = out / "failures" / r.name
        d.mkdir(parents=True, exist_ok=True)
        stem = d / f"worst_seed{o.case.seed}"
        run_case(o.case, video=str(stem) + ".mp4", plot=str(stem) + ".png")


def run_campaign(spec: CampaignSpec, out: Optional[str | pathlib.Path] = None, workers: Optional[int] = None,
                 scheduler: Optional[str] = None, serial: bool = False, runner: Optional[Callable] = None,
                 progress: bool = False) -> CampaignResult:
    """Run every case of ``spec`` and write the reports to ``out`` (None: no files).

    ``serial``: in this process; ``scheduler``: a Dask scheduler address; else a process pool
    of ``workers`` (default: the CPUs). ``runner(case) -> CaseOutcome`` replaces the simulation
    (tests)."""
    units = make_units(spec)
    results = run_units(units, runner=runner, workers=workers, scheduler=scheduler, serial=serial,
                        progress=_stderr_progress if progress else None)
    scenarios = aggregate(spec, units, results)
    paths = {}
    if out is not None:
        out = pathlib.Path(out)
        paths = write_reports(out, spec, scenarios)
        if spec.video and runner is None:
            _record_videos(out, scenarios)
    return CampaignResult(spec, scenarios, paths)
