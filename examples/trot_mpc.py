"""Your own trot loop: Go2 in MuJoCo, a convex MPC planning the stance forces every 10 ms and
wbid's whole-body QP tracking them at 1 kHz — the pieces `wbid trot` is made of, composed by hand.

Per tick: the controller's state → the planner (footholds re-aimed, lift-offs recorded) → its
reference (CoM path, stance set, swing trajectories) → the MPC (forces of the stance feet, re-planned
when due) → the controller (force, CoM, trunk, swing and posture tasks) → torques → MuJoCo.

    .venv/bin/python examples/trot_mpc.py [--quick]

Prints "name = value" lines (tests/python/test_examples.py checks them): the speed reached, the
controller's forces against the MPC's, the simulator's contact forces against the weight.
"""

import argparse

import numpy as np

from wbid.gait.trot import TrotParams, TrotPlanner
from wbid.robots import load_config
from wbid.sim import MujocoSim
from wbid.stand import settled_configuration
from wbid.trot_mpc import MpcParams, TrotMpc, base_state, single_body_inertia
from wbid.walk_controller import WalkController


def show(name, value):
    print(f"{name} = {float(value)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1.5 m instead of 4 m (CI)")
    distance = 1.5 if parser.parse_args().quick else 4.0

    config = load_config("go2")
    sim = MujocoSim(config)
    gains = config.trot_gains  # the config's gains with the MPC's forces tracked (w_force = 1)
    sim.reset(settled_configuration(sim, config, gains=gains))
    wc = WalkController(config, sim.urdf_text, gains=gains)
    q, v = sim.state()
    com0, feet0 = wc.start(q, v)

    params = TrotParams(speed=1.0, period=0.3, distance=distance)
    planner = TrotPlanner(wc.feet, feet0, com0, params)
    mpc = TrotMpc(planner, wc.mass, single_body_inertia(wc), wc.mu, MpcParams(dt=0.3 / 10))

    speeds, force_err, force_norm, weight_share = [], [], [], []
    for tick in range(int(round(planner.duration / sim.timestep))):
        t = tick * sim.timestep
        q, v = sim.state()
        touching = {f: c[0] for f, c in sim.foot_contacts().items()}
        mpc.observe(t, *base_state(wc), contacts=touching)
        for foot in planner.touchdown_candidates(t):  # a foot down early (or late) is in stance
            if touching[foot]:
                planner.touchdown(foot, t, sim.foot_positions()[foot])
        ref = mpc.plan(t, planner.reference(t))
        tau, sol = wc.control(q, v, ref)
        sim.step(tau)
        if planner.speed_scale(t)[0] == 1.0:  # at cruise
            speeds.append(sim.com_velocity()[0])
            for foot, f_mpc in (ref.forces or {}).items():
                force_err.append(np.linalg.norm(np.asarray(wc.ctrl.contact_force(foot)) - f_mpc))
                force_norm.append(np.linalg.norm(f_mpc))
            weight_share.append(sum(c[1][2] for c in sim.foot_contacts().values()) / (wc.mass * 9.81))

    show("mean_speed_cruise", np.mean(speeds))
    show("command_speed", params.speed)
    show("wbc_vs_mpc_force_rms_over_mean", np.sqrt(np.mean(np.square(force_err))) / np.mean(force_norm))
    show("sim_normal_force_over_weight", np.mean(weight_share))
    show("qp_failures", wc.failures)
    show("mpc_failures", mpc.failures)
    show("base_height_end", sim.base_height())


if __name__ == "__main__":
    main()
