"""The walk a campaign case will plan, computed without simulating (to check a spec)."""

from __future__ import annotations


import numpy as np

__all__ = ["planned_walk"]


def planned_walk(spec):
    """(robot config, planner: a crawl's or a biped's) of a case of ``spec``, planned from the reference standing
    pose (the simulated start is lower by the feet's sinking, a few mm: the timing is the same).
    Raises what the config loader or the planner raise for a bad robot or gait."""
    import pinocchio as pin

    from ..robots import build_model, load_config, reference_configuration
    from ..walk_planning import make_planner

    config = load_config(spec.robot)
    model = build_model(config)
    data = model.createData()
    q = reference_configuration(config, model)
    pin.framesForwardKinematics(model, data, q)
    feet = {f: np.array(data.oMf[model.getFrameId(f)].translation) for f in config.foot_frames}
    com = np.array(pin.centerOfMass(model, data, q))
    distance = None if spec.steps is not None else spec.distance
    return config, make_planner(config, feet, com, distance=distance, steps=spec.steps, **spec.gait)
