"""The walk's planner from a robot config: a crawl (:class:`wbid.gait.CrawlPlanner`) for four or
more point feet, a biped walk (:class:`wbid.gait.BipedPlanner`) for two soles; the gait
parameters from the config's ``[gait]`` table, then the caller's overrides."""

from __future__ import annotations

import math
from typing import Any, Optional

from .gait import BipedParams, BipedPlanner, CrawlParams, CrawlPlanner
from .robots import RobotConfig

__all__ = ["crawl_params", "biped_params", "is_biped", "make_planner"]

# Overrides a biped walk does not have (the crawl's CoM shifts between steps).
_CRAWL_ONLY = ("com_shift_duration", "com_margin")


def is_biped(config: RobotConfig) -> bool:
    """Two feet on soles: the biped walk."""
    return len(config.foot_frames) == 2 and config.has_soles


def crawl_params(config: RobotConfig, distance: Optional[float] = None, cycles: Optional[int] = None,
                 **overrides) -> CrawlParams:
    """Crawl parameters from ``config.gait`` (step_length, step_height, swing_duration,
    com_margin, com_shift_duration), then ``overrides`` (any CrawlParams field; None values are
    ignored). ``distance`` (m) or ``cycles`` (gait cycles) sets the length of the walk."""
    g = config.gait
    kw: dict[str, Any] = dict(
        step_length=g.step_length,
        step_height=g.step_height,
        swing_duration=g.swing_duration,
        com_margin=g.com_margin,
        com_shift_duration=g.com_shift_duration,
    )
    kw.update({k: v for k, v in overrides.items() if v is not None})
    if distance is not None:
        kw["distance"] = float(distance)
    elif cycles is not None:
        kw["n_cycles"] = int(cycles)
    return CrawlParams(**kw)


def biped_params(config: RobotConfig, distance: Optional[float] = None, steps: Optional[int] = None,
                 **overrides) -> BipedParams:
    """Biped walk parameters from ``config.gait`` (step_length, step_height, swing_duration as
    the single support, double_support_duration, zmp_offset), then ``overrides`` (BipedParams fields, or
    ``swing_duration``; None values are ignored). ``distance`` (m) or ``steps`` (foot steps)
    sets the length. Raises ValueError for a crawl-only override (com_shift_duration,
    com_margin)."""
    given = {k: v for k, v in overrides.items() if v is not None}
    bad = [k for k in given if k in _CRAWL_ONLY]
    if bad:
        raise ValueError(f"{', '.join(bad)}: a crawl's parameter (a biped walk has "
                         "double_support_duration and swing_duration)")
    g = config.gait
    kw: dict[str, Any] = dict(step_length=g.step_length, step_height=g.step_height,
                              single_support_duration=g.swing_duration,
                              double_support_duration=g.double_support_duration, zmp_offset=g.zmp_offset)
    if "swing_duration" in given:
        kw["single_support_duration"] = given.pop("swing_duration")
    kw.update(given)
    if distance is not None:
        kw["distance"] = float(distance)
    elif steps is not None:
        kw["n_steps"] = int(steps) if int(steps) != 1 else 2  # one step alone cannot end side by side
    return BipedParams(**kw)


def make_planner(config: RobotConfig, feet: dict, com, distance: Optional[float] = None,
                 steps: Optional[int] = None, **overrides):
    """The planner of ``config``'s walk from the feet's positions ``feet`` and the CoM ``com``:
    ``distance`` m straight ahead (or turning with ``yaw_rate``), or ``steps`` foot steps (a
    crawl rounds them up to whole gait cycles). Raises ValueError for parameters the gait
    cannot plan."""
    names = tuple(config.foot_frames)
    if is_biped(config):
        params = biped_params(config, distance=distance, steps=steps, **overrides)
        if params.pendulum_height is None:  # the height the walk lowers the CoM to first
            params.pendulum_height = float(com[2]) + float(config.base_height_offset)
        return BipedPlanner(names, feet, com, params, sole_size=config.sole_size)
    cycles = None if steps is None else max(0, math.ceil(int(steps) / len(names)))
    params = crawl_params(config, distance=None if steps is not None else distance, cycles=cycles,
                          **overrides)
    return CrawlPlanner(names, feet, com, params)
