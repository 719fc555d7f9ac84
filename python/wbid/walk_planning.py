"""The walk's planner from a robot config: a crawl (:class:`wbid.gait.CrawlPlanner`) for four or
more point feet, a biped walk (:class:`wbid.gait.BipedPlanner`) for two soles, a dynamic gait
(:class:`wbid.gait.TrotPlanner`: trot, pace, bound) when asked for; the gait parameters from the
config's ``[gait]`` (``[trot]``) table, then the caller's overrides."""

from __future__ import annotations

import math
from typing import Any, Optional

from .gait import BipedParams, BipedPlanner, CrawlParams, CrawlPlanner
from .robots import RobotConfig

__all__ = ["crawl_params", "biped_params", "trot_params", "is_biped", "is_dynamic", "make_planner",
           "commanded_planner", "check_gait", "DYNAMIC_GAITS"]

#: The gaits :class:`~wbid.gait.TrotPlanner` plans (under the convex MPC, :mod:`wbid.trot_mpc`).
DYNAMIC_GAITS = ("trot", "pace", "bound")

#: A gait's own defaults under the config's [trot] table: a bound keeps all four feet down 10 % of
#: each cycle (duty 0.6; at 0.5, front pair then hind pair, Go2 fell at its first steps).
_GAIT_DEFAULTS = {"bound": {"duty": 0.6}}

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


def is_dynamic(planner) -> bool:
    """A dynamic gait's planner (its forces come from the MPC)."""
    from .gait.trot import TrotPlanner

    return isinstance(planner, TrotPlanner)


def trot_params(config: RobotConfig, distance: Optional[float] = None, gait: str = "trot", **overrides):
    """(:class:`~wbid.gait.TrotParams`, :class:`~wbid.trot_mpc.MpcParams`) from ``config.trot``
    then ``overrides`` (fields of either; None values are ignored); ``distance`` (m). The MPC's
    step is the gait period over its horizon unless given (the horizon then spans one period:
    shorter, the diagonal support's roll and sway were not caught, :mod:`wbid.trot_mpc`)."""
    import dataclasses

    from .gait.trot import TrotParams
    from .trot_mpc import MpcParams

    kw = dict(config.trot)
    kw.update(_GAIT_DEFAULTS.get(gait, {}))
    kw.update({k: v for k, v in overrides.items() if v is not None})
    names = {f.name for f in dataclasses.fields(MpcParams)}
    mpc_kw = {k: kw.pop(k) for k in list(kw) if k in names}
    unknown = set(kw) - {f.name for f in dataclasses.fields(TrotParams)}
    if unknown:
        raise ValueError(f"unknown dynamic-gait parameters {sorted(unknown)}")
    kw["gait"] = gait
    kw["distance"] = None if distance is None else float(distance)
    params = TrotParams(**kw)
    if "dt" not in mpc_kw:
        mpc_kw["dt"] = params.resolved_gait().period / int(mpc_kw.get("horizon", MpcParams.horizon))
    return params, MpcParams(**mpc_kw)


def make_planner(config: RobotConfig, feet: dict, com, distance: Optional[float] = None,
                 steps: Optional[int] = None, gait: Optional[str] = None, **overrides):
    """The planner of ``config``'s walk from the feet's positions ``feet`` and the CoM ``com``:
    ``distance`` m straight ahead (or turning with ``yaw_rate``), or ``steps`` foot steps (a
    crawl rounds them up to whole gait cycles). Raises ValueError for parameters the gait
    cannot plan. ``gait``: one of :data:`DYNAMIC_GAITS` for a dynamic gait (a quadruped's; its
    planner, the MPC's params are ``planner.mpc_params``), None the robot's walk."""
    names = tuple(config.foot_frames)
    if gait is not None:
        from .gait.trot import TrotPlanner

        if gait not in DYNAMIC_GAITS:
            raise ValueError(f"unknown gait {gait!r} (dynamic gaits: {', '.join(DYNAMIC_GAITS)})")
        check_gait(config, gait)
        params, mpc = trot_params(config, distance=distance, gait=gait, **overrides)
        planner = TrotPlanner(names, feet, com, params)
        planner.mpc_params = mpc
        return planner
    if is_biped(config):
        params = biped_params(config, distance=distance, steps=steps, **overrides)
        if params.pendulum_height is None:  # the height the walk lowers the CoM to first
            params.pendulum_height = float(com[2]) + float(config.base_height_offset)
        return BipedPlanner(names, feet, com, params, sole_size=config.sole_size)
    cycles = None if steps is None else max(0, math.ceil(int(steps) / len(names)))
    params = crawl_params(config, distance=None if steps is not None else distance, cycles=cycles,
                          **overrides)
    return CrawlPlanner(names, feet, com, params)


def commanded_planner(config: RobotConfig, feet: dict, com, gait: str = "crawl", heading: float = 0.0):
    """The planner of a walk driven by a velocity command (``planner.command(speed, lateral_speed,
    yaw_rate)``, e.g. from a ROS ``Twist``), for a robot with four or more point feet:
    "crawl" — :class:`~wbid.gait.CommandedCrawl` (one cycle at a time, up to the config's step per
    cycle); a dynamic gait (:data:`DYNAMIC_GAITS`, four feet) —
    :class:`~wbid.gait.commanded_trot.CommandedTrot` under the MPC (``planner.mpc_params``), up to
    the config's ``[trot]`` speed forward, half of it sideways, 1 rad/s. Raises ValueError for a
    robot or gait it cannot walk (:func:`check_gait`)."""
    check_gait(config, gait)
    names = tuple(config.foot_frames)
    if gait == "crawl":
        from .gait import CommandedCrawl

        return CommandedCrawl(names, feet, com, crawl_params(config), initial_heading=heading)
    from .gait.commanded_trot import CommandedTrot

    params, mpc = trot_params(config, gait=gait)
    planner = CommandedTrot(names, feet, com, params, initial_heading=heading, max_speed=abs(params.speed),
                            max_lateral_speed=0.5 * abs(params.speed), max_yaw_rate=1.0)
    planner.mpc_params = mpc
    return planner


def check_gait(config: RobotConfig, gait: str) -> None:
    """ValueError when ``config`` cannot walk ``gait``: a crawl needs four or more point feet, a
    dynamic gait (:data:`DYNAMIC_GAITS`) four (:func:`make_planner`, :func:`commanded_planner`)."""
    if gait != "crawl" and gait not in DYNAMIC_GAITS:
        raise ValueError(f"unknown gait {gait!r} (crawl, {', '.join(DYNAMIC_GAITS)})")
    n = len(config.foot_frames)
    if config.has_soles or n < 4 or (gait != "crawl" and n != 4):
        need = "four or more point feet" if gait == "crawl" else "four point feet"
        raise ValueError(f"a {gait} needs {need}; robot {config.name!r} has {n}"
                         + (" soles" if config.has_soles else " feet"))
