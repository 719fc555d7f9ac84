"""Talos reaches for a point out of reach: strict priorities against weights.

Talos stands on two soles (SurfaceContacts). Tasks: the CoM held over the feet, the torso upright,
the left hand towards a target 1.2 m ahead (out of reach), a posture. Weighted: all at once, the
hand's weight pulling on the rest. Hierarchy: CoM ≻ torso ≻ hand ≻ posture: the hand gets what the
balance leaves it.

The simulation integrates the controller's own q̈ (Pinocchio's integrate, 1 kHz: the model's
dynamics with rigid soles, no simulator in between; MuJoCo with humanoid sole contacts is the
humanoid issue's). Prints the CoM and hand errors and writes a figure:

    python examples/talos_reach.py [--seconds 2.0] [--plot talos_reach.png]
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

import wbid
from wbid import problems

TARGET_OFFSET = np.array([1.2, 0.0, 0.1])  # from the hand's start: out of reach


def make_controller(priorities: bool):
    # The URDF's joint position and velocity limits as hard constraints (over 50 ms): with the
    # posture last, nothing else would stop an arm that reaches as far as it can.
    limits = wbid.JointLimitSettings(velocity=True, position=True, dt=0.05)
    robot, ctrl, q, com = problems.talos_standing("reduced", joint_limits=limits)
    torso = wbid.FrameTask(robot, "torso_2_link", name="torso", type=wbid.FrameTaskType.Orientation,
                           weight=1.0, kp=100.0, kd=20.0)
    hand = wbid.FrameTask(robot, "gripper_left_joint", name="hand", type=wbid.FrameTaskType.Position,
                          weight=1.0, kp=10.0, kd=6.3)
    ctrl.update(q, np.zeros(robot.nv))
    st = ctrl.state
    torso.set_reference(np.zeros(3), st.frame_rotation(robot.frame_id("torso_2_link")))
    target = st.frame_position(robot.frame_id("gripper_left_joint")) + TARGET_OFFSET
    hand.set_reference(target, np.eye(3))
    ctrl.add_task(torso)
    ctrl.add_task(hand)
    if priorities:
        for level, name in enumerate(("com", "torso", "hand", "posture")):
            ctrl.task(name).priority = level
    return robot, ctrl, q, np.array(st.com), target


def simulate(priorities: bool, seconds: float, dt: float = 1e-3) -> dict:
    robot, ctrl, q, com0, target = make_controller(priorities)
    v = np.zeros(robot.nv)
    hand_id = robot.frame_id("gripper_left_joint")
    log = {"t": [], "com_err": [], "hand_err": [], "tau_max": []}
    failed = None
    for k in range(int(seconds / dt)):
        sol = ctrl.step(q, v)
        if not sol.ok:  # the soles cannot hold any more (with rigid soles in this simulation: stop)
            failed = (k * dt, sol.message)
            break
        st = ctrl.state
        log["t"].append(k * dt)
        log["com_err"].append(float(np.linalg.norm(np.array(st.com)[:2] - com0[:2])))
        log["hand_err"].append(float(np.linalg.norm(np.array(st.frame_position(hand_id)) - target)))
        log["tau_max"].append(float(np.abs(sol.tau).max()))
        v = v + dt * np.asarray(sol.qdd)
        q = _integrate(q, v * dt)
    out = {key: np.array(val) for key, val in log.items()}
    out["failed"] = failed
    return out


def _integrate(q, dq):
    """q ⊕ dq on the free flyer (position, quaternion) and the joints."""
    out = q.copy()
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    out[:3] = q[:3] + R @ dq[:3]
    Rn = R @ pin.exp3(dq[3:6])
    quat = pin.Quaternion(Rn)
    quat.normalize()
    out[3:7] = quat.coeffs()  # x, y, z, w
    out[7:] = q[7:] + dq[6:]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--plot", default=None, help="write the figure (PNG)")
    args = ap.parse_args()
    runs = {"weighted": simulate(False, args.seconds), "priorities": simulate(True, args.seconds)}
    for name, log in runs.items():
        print(f"{name:10s}  CoM horizontal error max {1e3 * log['com_err'].max():7.2f} mm, "
              f"final {1e3 * log['com_err'][-1]:7.2f} mm;  hand error final {log['hand_err'][-1]:.3f} m;  "
              f"max |tau| {log['tau_max'].max():.0f} N m"
              + (f";  the QP had no solution at t = {log['failed'][0]:.3f} s" if log["failed"] else ""))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for name, log in runs.items():
            axes[0].plot(log["t"], 1e3 * log["com_err"], label=name)
            axes[1].plot(log["t"], log["hand_err"], label=name)
            axes[2].plot(log["t"], log["tau_max"], label=name)
        axes[0].set_ylabel("CoM error, horizontal (mm)")
        axes[1].set_ylabel("hand error (m)")
        axes[2].set_ylabel("max |τ| (N m)")
        axes[2].set_xlabel("t (s)")
        axes[0].legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)
        print(f"figure: {args.plot}")


if __name__ == "__main__":
    main()
