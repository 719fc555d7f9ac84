"""An MJCF robot: wbid's model and MuJoCo's from the same MJCF file — gymnasium's Ant (a PyPI wheel
ships it) — standing on its four feet in MuJoCo under wbid's torques.

The file gets what a controller needs and a URDF would have named: a site at each foot (the
centre of each ankle capsule's end cap, a foot sphere's centre as for the quadrupeds) and gear-1 motors (torques in N m; the
file's motors have gear 150 and ctrl in [-1, 1]). That edited MJCF, written once, is what both
read: ``wbid.RobotModel.from_mjcf`` (Pinocchio's parser: bodies and sites become frames, the
joints' armature is kept) and MuJoCo; at start the two readings are compared (every body's mass,
CoM and inertia, joint order, limits, armature) and a difference stops the run. The robot is dropped on the floor, then stands with a
point contact at each foot and tasks holding its torso where it settled.

    .venv/bin/python examples/mjcf_ant.py [--quick]

Prints "name = value" lines (tests/python/test_examples.py checks them): the masses, the torso's
drift, the feet's slip, the contact forces against the weight.
"""

import argparse
import importlib.util
import pathlib
import tempfile

import mujoco
import numpy as np
import pinocchio as pin

import wbid
from wbid.sim.conversions import JointMap
from wbid.sim.model_check import check_inertias

DT = 1e-3
ANKLES = ("left_ankle_geom", "right_ankle_geom", "third_ankle_geom", "fourth_ankle_geom")
TORQUE = 150.0  # N m: the file's gear x ctrl range


def show(name, value):
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}")


def ant_path() -> pathlib.Path:
    spec = importlib.util.find_spec("gymnasium")
    if spec is None:
        raise SystemExit("pip install gymnasium (its MuJoCo assets hold ant.xml)")
    return pathlib.Path(spec.submodule_search_locations[0]) / "envs" / "mujoco" / "assets" / "ant.xml"


def edited_mjcf(path: pathlib.Path) -> str:
    """The Ant's MJCF with a site at each foot (the ankle capsule's end cap), gear-1 motors and a
    1 kHz step."""
    spec = mujoco.MjSpec.from_file(str(path))
    for k, name in enumerate(ANKLES):
        geom = spec.geom(name)
        tip = np.asarray(geom.fromto[3:])
        geom.parent.add_site(name=f"foot_{k + 1}", pos=tip)  # its end cap's centre: a foot sphere
    for a in spec.actuators:
        a.gear[0] = 1.0
        a.ctrlrange = [-TORQUE, TORQUE]
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    return spec.to_xml()


def check_model(pin_model, mj) -> None:
    """Refuse to run if the two readings of the file differ: every moving body's mass, CoM and
    inertia, the total mass (wbid.sim.model_check), the joint order, limits and armature."""
    check_inertias(pin_model, mj, mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "torso"))
    hinges = [mj.joint(j).name for j in range(mj.njnt) if mj.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    if list(pin_model.names[2:]) != hinges:
        raise SystemExit(f"joint order differs: {list(pin_model.names[2:])} vs {hinges}")
    for name, a, b in (("lower limits", pin_model.lowerPositionLimit[7:], mj.jnt_range[1:, 0]),
                       ("upper limits", pin_model.upperPositionLimit[7:], mj.jnt_range[1:, 1]),
                       ("armature", pin_model.armature[6:], mj.dof_armature[6:])):
        if not np.allclose(a, b, rtol=0, atol=1e-9):
            raise SystemExit(f"{name} differ: {np.round(a, 6)} vs {np.round(b, 6)}")
    show("model_check", 1.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s of standing instead of 3 (CI)")
    seconds = 1.0 if parser.parse_args().quick else 3.0

    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "ant.xml"
        path.write_text(edited_mjcf(ant_path()))
        robot = wbid.RobotModel.from_mjcf(str(path))  # the controller's model ...
        mj = mujoco.MjModel.from_xml_path(str(path))  # ... and the simulator's, one file
        pin_model = pin.buildModelFromMJCF(str(path))
    jm = JointMap.from_models(pin_model, mj)
    check_model(pin_model, mj)
    data = mujoco.MjData(mj)
    show("mass_wbid", robot.mass)
    show("mass_mujoco", mj.body_subtreemass[1])

    # Drop it from the file's initial pose and let it settle with the motors off.
    mujoco.mj_resetData(mj, data)
    data.qpos[:] = mj.numeric("init_qpos").data
    for _ in range(1000):
        mujoco.mj_step(mj, data)
    q, v = jm.qpos_to_q(data.qpos), jm.qvel_to_v(data.qvel, jm.qpos_to_q(data.qpos))

    feet = [f"foot_{k + 1}" for k in range(4)]
    ctrl = wbid.Controller(robot)
    for f in feet:
        ctrl.add_contact(wbid.PointContact(robot, f, name=f, mu=1.0))
    torso = wbid.FrameTask(robot, "torso", weight=1.0, kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=1e-2, kp=10.0, kd=6.3)
    ctrl.add_task(torso)
    ctrl.add_task(posture)
    ctrl.update(q, v)
    start = np.array(ctrl.state.frame_position(robot.frame_id("torso")))
    torso.set_reference(start, np.array(ctrl.state.frame_rotation(robot.frame_id("torso"))))
    posture.set_reference_from_configuration(q)
    site = {f: mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_SITE, f) for f in feet}
    feet0 = {f: data.site_xpos[s].copy() for f, s in site.items()}

    failures, tau_max, forces = 0, 0.0, []
    for _ in range(int(round(seconds / DT))):
        q = jm.qpos_to_q(data.qpos)
        v = jm.qvel_to_v(data.qvel, q)
        sol = ctrl.step(q, v)
        failures += not sol.ok
        tau = np.clip(np.asarray(sol.tau), -TORQUE, TORQUE)
        tau_max = max(tau_max, float(np.abs(tau).max()))
        data.ctrl[:] = jm.tau_to_ctrl(tau)
        mujoco.mj_step(mj, data)
        forces.append(sum(np.asarray(ctrl.contact_force(f))[2] for f in feet))
    q = jm.qpos_to_q(data.qpos)
    ctrl.update(q, jm.qvel_to_v(data.qvel, q))
    end = np.array(ctrl.state.frame_position(robot.frame_id("torso")))
    show("torso_drift", np.linalg.norm(end - start))
    show("foot_slip_max", max(np.linalg.norm((data.site_xpos[s] - feet0[f])[:2]) for f, s in site.items()))
    show("contact_fz_over_mg", np.mean(forces[-100:]) / (robot.mass * 9.81))
    show("tau_max", tau_max)
    show("qp_failures", failures)


if __name__ == "__main__":
    main()
