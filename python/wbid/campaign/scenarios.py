"""The campaign's scenario table: scenario kind → how one magnitude and seed perturb a walk.

Each :class:`ScenarioKind` has a unit, the direction that is harder ("up": larger is worse;
"down": smaller is worse), its parameters with their defaults, which of them make a case
random (jitters; a scenario without any runs one seed: every seed would give the same walk —
unless the campaign's controller reads the EKF, whose sensor noise each seed draws anew),
and ``build(magnitude, params, rng, config)`` returning a :class:`CaseSetup` — keyword
arguments of :func:`wbid.walk.run_walk` and plant disturbances (:mod:`wbid.sim.disturbances`).
Adding a scenario is one entry of :data:`SCENARIOS`.

``rng`` is a ``numpy.random.Generator`` seeded from (seed, scenario name) only, so a seed gives
the same jitters at every magnitude of a bisection and in every process.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

import numpy as np

__all__ = ["ScenarioKind", "CaseSetup", "SCENARIOS"]


@dataclasses.dataclass
class CaseSetup:
    """What a scenario changes in one walk: run_walk keyword arguments (``sim`` included when
    the simulated world differs) and disturbances."""

    run_kwargs: dict = dataclasses.field(default_factory=dict)
    disturbances: list = dataclasses.field(default_factory=list)


@dataclasses.dataclass(frozen=True)
class ScenarioKind:
    unit: str
    harder: str
    params: dict  # name -> default
    build: Callable[[float, dict, np.random.Generator, Any], CaseSetup]
    random_params: tuple = ()  # params that draw from the seed when nonzero
    positive: bool = True  # magnitudes must be > 0 (else >= 0)
    always_random: bool = False  # e.g. sensor noise: every seed is another noise draw

    def is_random(self, params: dict) -> bool:
        return self.always_random or any(params.get(k) for k in self.random_params)


def _uniform(rng: np.random.Generator, half_width: float) -> float:
    # always draw, so that the other draws do not depend on which jitters are enabled
    u = float(rng.uniform(-1.0, 1.0))
    return u * half_width


def _push(magnitude, p, rng, config) -> CaseSetup:
    from ..sim.disturbances import Push

    delay = _uniform(rng, p["jitter_time"])
    angle = _uniform(rng, p["jitter_angle"])
    direction = p["direction"] if isinstance(p["direction"], str) else tuple(p["direction"])
    push = Push(magnitude, direction=direction, duration=p["duration"], time=p["time"],
                foot=p["foot"], phase=p["phase"], swing_index=p["swing_index"], frame=p["frame"],
                angle=angle, delay=delay)
    return CaseSetup(disturbances=[push])


def _payload(magnitude, p, rng, config) -> CaseSetup:
    from ..sim.disturbances import Payload

    return CaseSetup(disturbances=[Payload(magnitude, offset=tuple(p["offset"]), radius=p["radius"])])


def _mass_error(magnitude, p, rng, config) -> CaseSetup:
    """The plant's trunk mass × (1 + ``magnitude``): a point payload at the trunk's CoM (its
    inertia unchanged); the controller's model keeps the config's mass."""
    from ..robots import build_model

    return _payload(magnitude * float(build_model(config).inertias[1].mass), {"offset": [0.0, 0.0, 0.0], "radius": 0.0},
                    rng, config)


def _slope(magnitude, p, rng, config) -> CaseSetup:
    from ..sim.disturbances import Slope

    return CaseSetup(disturbances=[Slope(magnitude, direction=p["direction"])])


def _friction(magnitude, p, rng, config) -> CaseSetup:
    from ..sim.disturbances import FloorFriction

    return CaseSetup(disturbances=[FloorFriction(magnitude)])


def _soft_ground(magnitude, p, rng, config) -> CaseSetup:
    from ..sim import MujocoSim
    from ..sim.ground import GroundParams

    ground = GroundParams(magnitude, p["damping"], impedance=p["impedance"])
    return CaseSetup(run_kwargs={"sim": MujocoSim(config, ground=ground)})


def front_foot_x(config) -> float:
    """x of the front-most foot sphere's front edge at the reference standing pose (m)."""
    import pinocchio as pin

    from ..robots import build_model, reference_configuration

    model = build_model(config)
    data = model.createData()
    pin.framesForwardKinematics(model, data, reference_configuration(config, model))
    xs = [float(data.oMf[model.getFrameId(f)].translation[0]) for f in config.foot_frames]
    return max(xs) + float(config.foot_radius)


def _step(magnitude, p, rng, config) -> CaseSetup:
    from ..sim.disturbances import StepTerrain

    step = StepTerrain(front_foot_x(config) + p["ahead"], magnitude)
    return CaseSetup(run_kwargs={"sim": step.make_sim(config)}, disturbances=[step])


def _noise(magnitude, p, rng, config) -> CaseSetup:
    """Sensor noise × ``magnitude`` of the default :class:`wbid.sim.sensors.SensorParams`; the
    controller on the estimator's state; every seed another noise draw."""
    from ..sim.sensors import SensorParams

    return CaseSetup(run_kwargs={"sensors": SensorParams().scaled(magnitude), "seed": int(rng.integers(2**31)),
                                 "estimator": p["estimator"] or "ekf"})


def _combined_push(magnitude, p, rng, config) -> CaseSetup:
    """A push (``_push``) on a walk with other imperfections at once (the ``with_*`` parameters:
    sensor noise ×, latency s, control rate Hz, payload kg, floor μ; 0 / None: not applied)."""
    case = _push(magnitude, p, rng, config)
    if p["with_noise"]:
        case.run_kwargs.update(_noise(p["with_noise"], {"estimator": "ekf"}, rng, config).run_kwargs)
    if p["with_latency"]:
        case.run_kwargs["latency"] = p["with_latency"]
    if p["with_control_rate"]:
        case.run_kwargs["control_rate"] = p["with_control_rate"]
    if p["with_payload"]:
        case.disturbances += _payload(p["with_payload"], {"offset": [0.0, 0.0, 0.0], "radius": 0.0}, rng,
                                      config).disturbances
    if p["with_friction"]:
        case.disturbances += _friction(p["with_friction"], {}, rng, config).disturbances
    return case


_PUSH_PARAMS = dict(direction="towards_foot", frame="heading", duration=0.1, time=None, foot=None,
                    phase=None, swing_index=0, jitter_time=0.0, jitter_angle=0.0)

#: kind -> ScenarioKind. ``magnitude`` units: push N, payload kg, latency s, control_rate Hz,
#: friction μ, soft_ground N/m per foot, step m, noise × the default sensor noise, combined_push N
#: (a push on a walk with other imperfections, the ``with_*`` parameters), slope deg (uphill
#: along ``direction``), mass_error the trunk's mass fraction added (0.5: +50 %).
SCENARIOS: dict[str, ScenarioKind] = {
    "push": ScenarioKind("N", "up", dict(_PUSH_PARAMS), _push, random_params=("jitter_time", "jitter_angle"),
                         positive=False),
    "combined_push": ScenarioKind(
        "N", "up", dict(_PUSH_PARAMS, with_noise=0.0, with_latency=0.0, with_control_rate=None, with_payload=0.0,
                        with_friction=None),
        _combined_push, random_params=("jitter_time", "jitter_angle", "with_noise"), positive=False),
    "payload": ScenarioKind("kg", "up", dict(offset=[0.0, 0.0, 0.0], radius=0.0), _payload, positive=False),
    "latency": ScenarioKind("s", "up", {}, lambda m, p, r, c: CaseSetup({"latency": m}), positive=False),
    "control_rate": ScenarioKind("Hz", "down", {}, lambda m, p, r, c: CaseSetup({"control_rate": m})),
    "friction": ScenarioKind("μ", "down", {}, _friction),
    "soft_ground": ScenarioKind("N/m", "down", dict(damping=200.0, impedance=0.3), _soft_ground),
    "step": ScenarioKind("m", "up", dict(ahead=0.05), _step, positive=False),
    "noise": ScenarioKind("×", "up", dict(estimator="ekf"), _noise, positive=False, always_random=True),
    "slope": ScenarioKind("deg", "up", dict(direction="forward"), _slope, positive=False),
    "mass_error": ScenarioKind("× trunk mass", "up", {}, _mass_error, positive=False),
}
