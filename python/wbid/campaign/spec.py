"""Campaign spec: a TOML file read into :class:`CampaignSpec`, every key checked.

::

    [campaign]
    name = "quick"              # default: the file's stem
    robot = "hyq"               # bundled config or a TOML path (relative to the spec's folder)
    distance = 0.15             # m per case (or: steps = 4); 0 = stand in place (≈ 1 s)
    seeds = 5                   # number of seeds (0..n-1) or a list of seeds; a scenario with
                                # nothing random runs the first only, unless the controller
                                # reads the EKF (every seed another sensor-noise draw)
    survival = "no_fall"        # or "checks": also the robot config's [checks] (result.ok)
    gait = { swing_duration = 0.25 }   # optional CrawlParams overrides
    controller = { friction_margin = 0.0 }   # optional WalkController arguments (a variant)
    video = false               # re-run the boundary failure of each scenario with a video

    [scenarios.push_lh]         # one table per scenario; the name is free
    kind = "push"               # push, payload, latency, control_rate, friction, soft_ground, step, noise,
                                # combined_push, slope, mass_error
    foot = "lh_foot"            # the kind's own parameters (see docs/campaign.md)
    phase = 0.5
    bisect = { low = 0, high = 600, tolerance = 20 }   # or: magnitudes = [50, 100, 200]
    goal = 100                  # optional: every seed must survive at least this (exit code 1)
    seeds = 5                   # optional: this scenario's own seeds

Errors are :class:`SpecError` (a ValueError) naming the key, e.g.
``quick.toml: scenarios.push_lh.phse: unknown key (allowed: ...)``.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import tomllib
from typing import Any, Optional

from .scenarios import SCENARIOS

__all__ = ["CampaignSpec", "ScenarioSpec", "SpecError", "load_spec", "parse_spec"]

_CAMPAIGN_KEYS = {"name", "robot", "distance", "steps", "seeds", "survival", "gait", "controller", "video"}
_SCENARIO_KEYS = {"kind", "magnitudes", "bisect", "goal", "seeds"}
_BISECT_KEYS = {"low", "high", "tolerance"}
DEFAULT_SEEDS = 5


class SpecError(ValueError):
    """A bad campaign spec (exit code 2); the message names the key."""


@dataclasses.dataclass(frozen=True)
class ScenarioSpec:
    """One scenario: its kind, the kind's parameters (defaults filled in), either fixed
    ``magnitudes`` or a ``bisect`` range (low, high, tolerance), its seeds and optional goal."""

    name: str
    kind: str
    params: dict
    seeds: tuple
    magnitudes: Optional[tuple] = None
    bisect: Optional[tuple] = None
    goal: Optional[float] = None

    @property
    def harder(self) -> str:
        return SCENARIOS[self.kind].harder

    @property
    def unit(self) -> str:
        return SCENARIOS[self.kind].unit


@dataclasses.dataclass(frozen=True)
class CampaignSpec:
    name: str
    robot: str
    distance: Optional[float]
    steps: Optional[int]
    survival: str
    gait: dict
    scenarios: tuple
    video: bool = False
    source: str = "spec"
    controller: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _number(value: Any, key: str, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f"{key}: must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise SpecError(f"{key}: must be > 0, got {value!r}")
    if nonneg and not value >= 0:
        raise SpecError(f"{key}: must be >= 0, got {value!r}")
    return float(value)


def _table(value: Any, key: str) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"{key}: must be a table, got {value!r}")
    return value


def _unknown(table: dict, allowed, key: str) -> None:
    for k in table:
        if k not in allowed:
            raise SpecError(f"{key}.{k}: unknown key (allowed: {', '.join(sorted(allowed))})")


def _seeds(value: Any, key: str) -> tuple:
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 1:
            raise SpecError(f"{key}: at least 1 seed, got {value}")
        return tuple(range(value))
    if isinstance(value, list) and value and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                                                 for s in value):
        if len(set(value)) != len(value):
            raise SpecError(f"{key}: repeated seeds in {value}")
        return tuple(value)
    raise SpecError(f"{key}: a number of seeds (>= 1) or a list of distinct integers >= 0, got {value!r}")


def _param(kind: str, name: str, value: Any, default: Any, key: str) -> Any:
    """A scenario parameter, checked against the type of its default."""
    if name == "direction" and kind == "slope":
        from ..sim.disturbances import SLOPE_DIRECTIONS

        if isinstance(value, str) and value in SLOPE_DIRECTIONS:
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return _number(value, key)
        raise SpecError(f"{key}: one of {', '.join(SLOPE_DIRECTIONS)} or an angle (deg) from the heading, "
                        f"got {value!r}")
    if name == "direction":
        from ..sim.disturbances import PUSH_DIRECTIONS

        if isinstance(value, str) and value in PUSH_DIRECTIONS:
            return value
        if isinstance(value, list) and len(value) == 3:
            vec = [_number(x, key) for x in value]
            if any(vec):
                return vec
        raise SpecError(f"{key}: one of {', '.join(PUSH_DIRECTIONS)} or a nonzero [x, y, z], got {value!r}")
    if name == "offset":
        if not (isinstance(value, list) and len(value) == 3):
            raise SpecError(f"{key}: a vector [x, y, z] (m), got {value!r}")
        return [_number(x, key) for x in value]
    if name in ("foot", "frame", "estimator"):
        if not isinstance(value, str):
            raise SpecError(f"{key}: must be a string, got {value!r}")
        if name == "frame" and value not in ("world", "heading"):
            raise SpecError(f"{key}: 'world' or 'heading', got {value!r}")
        return value
    if name == "swing_index":
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
            raise SpecError(f"{key}: an integer >= 0, got {value!r}")
        return value
    if name == "phase" and not (0.0 <= _number(value, key) <= 1.0):
        raise SpecError(f"{key}: a fraction of the swing in [0, 1], got {value!r}")
    positive = name in ("duration", "impedance")
    nonneg = name in ("jitter_time", "jitter_angle", "damping", "radius", "time")
    return _number(value, key, positive=positive, nonneg=nonneg)


def _magnitude(value, key: str, positive: bool) -> float:
    return _number(value, key, positive=positive, nonneg=not positive)


def _scenario(name: str, table: dict, default_seeds: tuple, key: str, estimated: bool = False) -> ScenarioSpec:
    """``estimated``: the campaign's controller reads the EKF's state, so every seed is another
    sensor-noise draw and each scenario runs all its seeds."""
    table = _table(table, key)
    kind = table.get("kind")
    if kind not in SCENARIOS:
        raise SpecError(f"{key}.kind: one of {', '.join(SCENARIOS)}, got {kind!r}")
    sk = SCENARIOS[kind]
    _unknown(table, _SCENARIO_KEYS | set(sk.params), key)
    params = dict(sk.params)
    for k, v in table.items():
        if k in sk.params:
            params[k] = _param(kind, k, v, sk.params[k], f"{key}.{k}")
    if kind in ("push", "combined_push"):
        if (params["time"] is None) == (params["phase"] is None):
            raise SpecError(f"{key}: a push needs exactly one of 'time' (s) and 'phase' (with 'foot')")
        if params["phase"] is not None and params["foot"] is None:
            raise SpecError(f"{key}.foot: a swing-phase push needs the foot whose swing triggers it")
        if params["direction"] in ("towards_foot", "away_from_foot") and params["foot"] is None:
            raise SpecError(f"{key}.direction: {params['direction']!r} needs a 'foot'")
    if ("magnitudes" in table) == ("bisect" in table):
        raise SpecError(f"{key}: give exactly one of 'magnitudes' (a list) and 'bisect' (a table)")
    magnitudes = bisect = None
    if "magnitudes" in table:
        mags = table["magnitudes"]
        if not isinstance(mags, list) or not mags:
            raise SpecError(f"{key}.magnitudes: a non-empty list of numbers, got {mags!r}")
        magnitudes = tuple(_magnitude(m, f"{key}.magnitudes", sk.positive) for m in mags)
    else:
        b = _table(table["bisect"], f"{key}.bisect")
        _unknown(b, _BISECT_KEYS, f"{key}.bisect")
        missing = _BISECT_KEYS - set(b)
        if missing:
            raise SpecError(f"{key}.bisect: missing {', '.join(sorted(missing))}")
        low = _magnitude(b["low"], f"{key}.bisect.low", sk.positive)
        high = _magnitude(b["high"], f"{key}.bisect.high", sk.positive)
        if not low < high:
            raise SpecError(f"{key}.bisect: low must be < high, got [{low}, {high}]")
        tol = _number(b["tolerance"], f"{key}.bisect.tolerance", positive=True)
        bisect = (low, high, tol)
    if kind == "slope" and max(magnitudes or bisect[:2]) >= 45.0:
        raise SpecError(f"{key}: a slope must be below 45 deg, got {max(magnitudes or bisect[:2]):g}")
    goal = _number(table["goal"], f"{key}.goal") if "goal" in table else None
    seeds = _seeds(table["seeds"], f"{key}.seeds") if "seeds" in table else default_seeds
    if not (estimated or sk.is_random(params)):
        seeds = seeds[:1]  # nothing random: every seed would run the same walk
    return ScenarioSpec(name, kind, params, seeds, magnitudes, bisect, goal)


def parse_spec(data: dict, source: str = "spec", base_dir: Optional[pathlib.Path] = None) -> CampaignSpec:
    """CampaignSpec of a parsed TOML document; SpecError naming the key on any problem."""
    try:
        return _parse(data, source, base_dir)
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None


def _parse(data: dict, source: str, base_dir: Optional[pathlib.Path]) -> CampaignSpec:
    _unknown(data, {"campaign", "scenarios"}, "")
    c = _table(data.get("campaign", {}), "campaign")
    _unknown(c, _CAMPAIGN_KEYS, "campaign")
    robot = c.get("robot", "hyq")
    if not isinstance(robot, str):
        raise SpecError(f"campaign.robot: a config name or path, got {robot!r}")
    if robot.endswith(".toml") and base_dir is not None and not pathlib.Path(robot).is_absolute():
        robot = str((base_dir / robot).resolve())
    if "distance" in c and "steps" in c:
        raise SpecError("campaign: give one of 'distance' and 'steps'")
    distance = _number(c["distance"], "campaign.distance", nonneg=True) if "distance" in c else None
    steps = None
    if "steps" in c:
        steps = c["steps"]
        if not (isinstance(steps, int) and not isinstance(steps, bool) and steps >= 1):
            raise SpecError(f"campaign.steps: an integer >= 1, got {steps!r}")
    if distance is None and steps is None:
        distance = 1.0
    survival = c.get("survival", "no_fall")
    if survival not in ("no_fall", "checks"):
        raise SpecError(f"campaign.survival: 'no_fall' or 'checks', got {survival!r}")
    gait = _gait(_table(c.get("gait", {}), "campaign.gait"))
    video = c.get("video", False)
    if not isinstance(video, bool):
        raise SpecError(f"campaign.video: true or false, got {video!r}")
    seeds = _seeds(c.get("seeds", DEFAULT_SEEDS), "campaign.seeds")
    tables = _table(data.get("scenarios", {}), "scenarios")
    if not tables:
        raise SpecError("scenarios: no scenario (add a [scenarios.NAME] table)")
    controller = _controller(_table(c.get("controller", {}), "campaign.controller"))
    estimated = controller.get("estimator") == "ekf"
    scenarios = tuple(_scenario(n, t, seeds, f"scenarios.{n}", estimated) for n, t in tables.items())
    name = c.get("name", pathlib.Path(source).stem)
    if not isinstance(name, str) or not name:
        raise SpecError(f"campaign.name: a non-empty string, got {name!r}")
    spec = CampaignSpec(name, robot, distance, steps, survival, gait, scenarios, video, source, controller)
    _check_against_robot(spec)
    return spec


def _gait(table: dict) -> dict:
    from ..gait import CrawlParams

    allowed = {f.name for f in dataclasses.fields(CrawlParams)} - {"distance", "n_cycles", "forward_speed"}
    _unknown(table, allowed, "campaign.gait")
    return {k: _number(v, f"campaign.gait.{k}") for k, v in table.items()}


# WalkController arguments a campaign may set (numbers, and switches written as booleans).
_CONTROLLER_KEYS = {"force_regularization": float, "friction_margin": float, "relaxation": bool,
                    "damping_compensation": bool, "friction_compensation": bool, "torque_limits": bool,
                    "push_recovery": bool, "estimator": str}


def _controller(table: dict) -> dict:
    """WalkController keyword arguments of a variant (e.g. the controller before a change)."""
    _unknown(table, set(_CONTROLLER_KEYS), "campaign.controller")
    out = {}
    for k, v in table.items():
        key = f"campaign.controller.{k}"
        if k == "estimator":  # the state every case's controller reads
            if v not in ("truth", "ekf"):
                raise SpecError(f"{key}: 'truth' or 'ekf', got {v!r}")
            if v == "ekf":
                out[k] = v
        elif _CONTROLLER_KEYS[k] is bool:
            if not isinstance(v, bool):
                raise SpecError(f"{key}: true or false, got {v!r}")
            out[k] = v
        else:
            out[k] = _number(v, key, nonneg=True)
    return out


def _check_against_robot(spec: CampaignSpec) -> None:
    """The robot config loads, the feet named by the scenarios exist, and the time / swing
    that triggers each push is inside the planned walk (else the push would silently never
    happen and the case would 'survive')."""
    from .plan import planned_walk

    try:
        config, planner = planned_walk(spec)
    except (OSError, ValueError, KeyError, TypeError, tomllib.TOMLDecodeError) as e:
        raise SpecError(f"campaign (robot {spec.robot!r}, gait): {' '.join(str(e).split())}") from None
    for s in spec.scenarios:
        key = f"scenarios.{s.name}"
        foot = s.params.get("foot")
        if foot is not None and foot not in config.foot_frames:
            raise SpecError(f"{key}.foot: {foot!r} is not a foot of {config.name} ({', '.join(config.foot_frames)})")
        if s.kind != "push":
            continue
        p = s.params
        if p["time"] is not None and p["time"] + p["jitter_time"] >= planner.duration:
            raise SpecError(f"{key}.time: {p['time']} s (+ jitter) is after the end of the walk "
                            f"({planner.duration:.3g} s): lengthen campaign.distance")
        if p["phase"] is not None:
            swings = [ph for ph in planner.phases if ph.kind == "swing" and ph.foot == foot]
            if p["swing_index"] >= len(swings):
                raise SpecError(f"{key}.swing_index: the walk has {len(swings)} swing(s) of {foot}: "
                                "lengthen campaign.distance")


def load_spec(path: str | pathlib.Path) -> CampaignSpec:
    """Read and check a campaign TOML file."""
    path = pathlib.Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: invalid TOML: {e}") from None
    return parse_spec(data, str(path), path.parent)
