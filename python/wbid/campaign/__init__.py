"""Fault campaigns: how hard a push, how heavy a payload, how slippery a floor ... a walk survives.

``wbid campaign SPEC.toml`` (or :func:`run_campaign`) runs every scenario of a TOML spec
(:mod:`.spec`) at fixed magnitudes or bisects its survival boundary (:mod:`.bisection`) for
several seeds, on a process pool or a Dask cluster (:mod:`.executors`), and writes survival
tables, plots and the failed cases (:mod:`.report`). Scenarios: :data:`.scenarios.SCENARIOS`.
See docs/campaign.md.
"""

from .bisection import BisectionResult, bisect_boundary
from .cases import Case, CaseOutcome, run_case
from .run import CampaignResult, run_campaign
from .scenarios import SCENARIOS
from .spec import CampaignSpec, ScenarioSpec, SpecError, load_spec, parse_spec

__all__ = ["BisectionResult", "bisect_boundary", "Case", "CaseOutcome", "run_case", "CampaignResult",
           "run_campaign", "SCENARIOS", "CampaignSpec", "ScenarioSpec", "SpecError", "load_spec",
           "parse_spec"]
