"""Pinocchio <-> MuJoCo vectors of a fixed-base robot (an arm): the joints only.

Same index maps and method names as :class:`~wbid.sim.conversions.JointMap` (q = joint angles,
v = joint rates, no base block), so :class:`~wbid.sim.MujocoSim` reads and drives an arm as it
does a legged robot.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .conversions import JointMap

__all__ = ["FixedBaseJointMap"]


def _scatter(name: str, values, index: np.ndarray, size: int, out=None) -> np.ndarray:
    """out[index] = values (a zero vector of ``size`` when ``out`` is None), sizes checked."""
    values = np.asarray(values, dtype=float)
    if values.shape != (len(index),):
        raise ValueError(f"{name} must have shape ({len(index)},), got {values.shape}")
    out = np.zeros(size) if out is None else out
    out[index] = values
    return out


@dataclasses.dataclass(frozen=True)
class FixedBaseJointMap(JointMap):
    """A :class:`JointMap` without the free-flyer block: Pinocchio q = v = the joints."""

    @property
    def nq(self) -> int:
        return self.n_joints

    @property
    def nv(self) -> int:
        return self.n_joints

    @classmethod
    def from_models(cls, pin_model, mj_model) -> "FixedBaseJointMap":
        """From a fixed-base Pinocchio model and a compiled MjModel without a free joint."""
        import mujoco

        names = [pin_model.names[j] for j in range(1, pin_model.njoints)]
        bad = [n for n in names if pin_model.joints[pin_model.getJointId(n)].nq != 1]
        if bad:
            raise ValueError(f"joints {bad} are not 1-dof joints")
        names.sort(key=lambda n: pin_model.joints[pin_model.getJointId(n)].idx_v)
        hinge = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        joints = [j for j in range(mj_model.njnt) if int(mj_model.jnt_type[j]) in hinge]
        act = [mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, int(mj_model.actuator_trnid[a, 0]))
               if int(mj_model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) else ""
               for a in range(mj_model.nu)]
        base = JointMap.from_names(
            names, [mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints],
            [int(mj_model.jnt_qposadr[j]) for j in joints], [int(mj_model.jnt_dofadr[j]) for j in joints],
            act, mj_model.nq, mj_model.nv)
        return cls(**{f.name: getattr(base, f.name) for f in dataclasses.fields(JointMap)})

    def qpos_to_q(self, qpos):
        return np.asarray(qpos, dtype=float)[self.qpos_index].copy()

    def q_to_qpos(self, q, qpos=None):
        return _scatter("q", q, self.qpos_index, self.nq_mj, qpos)

    def velocity_map(self, q):
        T = np.zeros((self.nv_mj, self.nv))
        T[self.qvel_index, np.arange(self.n_joints)] = 1.0
        return T

    def qvel_to_v(self, qvel, q):
        return np.asarray(qvel, dtype=float)[self.qvel_index].copy()

    def v_to_qvel(self, v, q, qvel=None):
        return _scatter("v", v, self.qvel_index, self.nv_mj, qvel)

    def qacc_to_a(self, qacc, q, v):
        return np.asarray(qacc, dtype=float)[self.qvel_index].copy()

    def a_to_qacc(self, a, q, v):
        out = np.zeros(self.nv_mj)
        out[self.qvel_index] = a
        return out

    def qfrc_to_pin(self, qfrc, q):
        return np.asarray(qfrc, dtype=float)[self.qvel_index].copy()
