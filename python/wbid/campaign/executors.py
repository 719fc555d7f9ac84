"""Run a campaign's units serially, on a local process pool, or on a Dask cluster.

Every unit is independent (a bisection is one unit), so each executor just maps
:func:`~wbid.campaign.units.run_unit` over the units; the results are returned in the units'
order whatever order they finish in, so the reports do not depend on the executor.

- serial: in this process (debugging, tests with an injected runner);
- ``workers`` N: ``concurrent.futures.ProcessPoolExecutor`` with the "spawn" start method (a
  fresh interpreter per worker: forking a process that holds MuJoCo and Dask threads is not
  safe);
- ``scheduler`` "tcp://HOST:PORT": a ``dask.distributed.Client`` of a running cluster (its
  workers must import the same wbid, see docs/campaign.md).
"""

from __future__ import annotations

import concurrent.futures
import functools
import multiprocessing
import os
from typing import Callable, Optional, Sequence

from .units import BisectUnit, UnitResult, run_unit

__all__ = ["run_units", "default_workers"]


def default_workers() -> int:
    """Worker processes by default: the CPUs this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _label(unit) -> str:
    what = "bisection" if isinstance(unit, BisectUnit) else f"magnitude {unit.case.magnitude:g}"
    return f"{unit.scenario} seed {unit.seed} {what}"


def run_units(units: Sequence, runner=None, workers: Optional[int] = None, scheduler: Optional[str] = None,
              serial: bool = False, progress: Optional[Callable[[int, int, str], None]] = None) -> list[UnitResult]:
    """Results of ``units`` in their order. ``runner``: the case runner (default: simulate)."""
    fn = run_unit if runner is None else functools.partial(run_unit, runner=runner)
    n = len(units)
    note = progress or (lambda i, total, label: None)
    if serial:
        out = []
        for i, u in enumerate(units):
            out.append(fn(u))
            note(i + 1, n, _label(u))
        return out
    if scheduler is not None:
        return _run_dask(fn, units, scheduler, note)
    workers = workers or default_workers()
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, max(1, n)), mp_context=ctx) as ex:
        futures = {ex.submit(fn, u): i for i, u in enumerate(units)}
        results: list = [None] * n
        for done, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            i = futures[fut]
            results[i] = fut.result()
            note(done, n, _label(units[i]))
    return results


def _run_dask(fn, units, scheduler: str, note) -> list:
    try:
        from dask.distributed import Client, as_completed
    except ImportError as e:
        raise RuntimeError("--scheduler needs Dask: pip install 'wbid[campaign]' (dask[distributed])") from e
    with Client(scheduler) as client:
        # pure=False: two units never share a result (Dask would otherwise key them by value)
        futures = [client.submit(fn, u, pure=False) for u in units]
        index = {f.key: i for i, f in enumerate(futures)}
        results: list = [None] * len(units)
        for done, fut in enumerate(as_completed(futures), 1):
            i = index[fut.key]
            results[i] = fut.result()
            note(done, len(units), _label(units[i]))
    return results
