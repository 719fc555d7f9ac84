"""One campaign case: a walk with one scenario at one magnitude and seed, and its outcome.

:class:`Case` is plain data (picklable: it travels to process-pool and Dask workers);
:func:`run_case` simulates it and returns a :class:`CaseOutcome` holding only deterministic
numbers (the wall-clock timings of the summary are dropped), so that the same spec gives the
same outcomes whatever runs it.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from typing import Optional

import numpy as np

from .scenarios import SCENARIOS

__all__ = ["Case", "CaseOutcome", "run_case", "case_rng", "sensor_seed"]

# Wall-clock entries of a walk summary: they differ from run to run.
_TIMING_KEYS = ("wall_time", "step_time_median_us", "step_time_p99_us")


@dataclasses.dataclass(frozen=True)
class Case:
    """Everything a worker needs to run one case (no live objects)."""

    scenario: str
    kind: str
    params: dict
    magnitude: float
    seed: int
    robot: str
    distance: Optional[float]
    steps: Optional[int]
    gait: dict
    survival: str = "no_fall"
    controller: dict = dataclasses.field(default_factory=dict)  # WalkController arguments

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass
class CaseOutcome:
    """survived; summary (the walk's, without timings; NaN → None); failed_checks; records of
    the disturbances; error: the exception text when the case could not run (counted as not
    survived, and reported)."""

    case: Case
    survived: bool
    summary: dict
    failed_checks: list
    records: list
    error: Optional[str] = None

    def to_dict(self) -> dict:
        return {"case": self.case.to_dict(), "survived": self.survived, "summary": self.summary,
                "failed_checks": self.failed_checks, "records": self.records, "error": self.error}


def case_rng(scenario: str, seed: int) -> np.random.Generator:
    """The case's random generator: from the seed and the scenario name only (crc32, not
    Python's per-process ``hash``), the same in every process and at every magnitude."""
    return np.random.default_rng([int(seed), zlib.crc32(scenario.encode())])


def sensor_seed(seed: int) -> int:
    """run_walk's sensor-noise ``seed`` of a case of campaign seed ``seed`` whose controller reads
    the estimator and whose scenario sets no noise seed itself (the ``noise`` scenario draws its
    own): the campaign seed itself, so seed k's noise is ``wbid walk --estimator ekf --seed k``'s
    and the same in every scenario and at every magnitude."""
    return int(seed)


def _clean(value):
    """JSON-friendly copy: numpy scalars / arrays to Python, NaN / inf to None."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_clean(v) for v in value]
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    return value


def walk_arguments(case: Case, config, **extra):
    """(run_walk keyword arguments, disturbances) of a case."""
    kind = SCENARIOS[case.kind]
    setup = kind.build(case.magnitude, case.params, case_rng(case.scenario, case.seed), config)
    kw = dict(distance=case.distance, steps=case.steps, gait_overrides=dict(case.gait), progress=False)
    controller = dict(case.controller)
    for key in ("force_regularization", "friction_margin", "push_recovery", "estimator"):  # run_walk's own
        if key in controller:
            kw[key] = controller.pop(key)
    if controller:
        import functools

        from ..walk_controller import WalkController

        kw["controller_factory"] = functools.partial(WalkController, **controller)
    kw.update(setup.run_kwargs)
    if kw.get("estimator") not in (None, "truth") and "seed" not in setup.run_kwargs:
        kw["seed"] = sensor_seed(case.seed)  # the seed chooses the sensor-noise draw
    kw.update(extra)
    return kw, setup.disturbances


def run_case(case: Case, **extra) -> CaseOutcome:
    """Simulate ``case`` (``extra``: more run_walk arguments, e.g. ``video=...`` to record a
    failure). A push that never started is an error, not a survival."""
    from ..robots import load_config
    from ..walk import run_walk

    config = load_config(case.robot)
    kw, disturbances = walk_arguments(case, config, **extra)
    result = run_walk(config, disturbances=disturbances, **kw)
    records = [_clean(d.record()) for d in disturbances]
    summary = _clean({k: v for k, v in result.summary.items() if k not in _TIMING_KEYS})
    failed = list(result.failed_checks)
    survived = not result.summary["fell"] if case.survival == "no_fall" else not failed
    error = None
    missed = [r for r in records if r.get("type") == "push" and not r.get("triggered")]
    if missed and not result.summary["fell"]:
        error = "the push never started (the walk ended before its trigger)"
        survived = False
    return CaseOutcome(case, bool(survived), summary, failed, records, error)


def safe_run_case(case: Case, runner=run_case) -> CaseOutcome:
    """``runner(case)``, an exception turned into an outcome with ``error`` (a case that
    cannot run is not survived, and the report lists it)."""
    try:
        return runner(case)
    except Exception as e:  # noqa: BLE001 - reported per case, the campaign goes on
        return CaseOutcome(case, False, {}, [], [], f"{type(e).__name__}: {' '.join(str(e).split())}")
